// An independent Foxglove client for the tonus-viz test (tests/viz/viz_test.cpp):
// @foxglove/ws-protocol's FoxgloveClient over Node's WebSocket (node --experimental-websocket),
// CDR decoded with @foxglove/cdr's CdrReader following idl/ArmStiffness.idl field by field.
//   node --experimental-websocket foxglove_client.js URL READY_FILE OUT_JSON
// Subscribes to /tonus/arm/stiffness and /tonus/viz/scene, writes READY_FILE once subscribed,
// and on SIGTERM/SIGINT writes what it received to OUT_JSON and exits 0.
"use strict";
const fs = require("fs");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { CdrReader } = require("@foxglove/cdr");

const [url, readyFile, outFile] = process.argv.slice(2);
const result = { serverInfo: null, channels: [], stiffness: [], scenes: [], errors: [] };
const subs = new Map();  // subscription id -> topic

// idl/ArmStiffness.idl, in order (XCDR1: the reader aligns each field to its size).
function decodeStiffness(bytes) {
  const r = new CdrReader(bytes);
  const m = {};
  m.stamp_ns = r.int64().toString();
  m.source_stamp_ns = r.int64().toString();
  m.k = Array.from(r.float64Array(9));
  m.has_6x6 = r.uint8() !== 0;
  m.k6 = Array.from(r.float64Array(36));
  m.c = r.float64();
  m.p = r.float64();
  m.manipulability = r.float64();
  m.method = r.uint8();
  m.valid = r.uint8() !== 0;
  m.degraded = r.uint8() !== 0;
  m.kind = r.kind;
  return m;
}

const client = new FoxgloveClient({
  ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
client.on("error", (e) => result.errors.push(String(e && e.message ? e.message : e)));
client.on("serverInfo", (info) => (result.serverInfo = info));
client.on("advertise", (channels) => {
  for (const c of channels) {
    result.channels.push({ id: c.id, topic: c.topic, encoding: c.encoding, schemaName: c.schemaName,
      schemaEncoding: c.schemaEncoding, schemaLength: c.schema.length });
    if (c.topic === "/tonus/arm/stiffness" || c.topic === "/tonus/viz/scene")
      subs.set(client.subscribe(c.id), c.topic);
  }
  if (subs.size === 2) fs.writeFileSync(readyFile, "subscribed\n");
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const topic = subs.get(subscriptionId);
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  if (topic === "/tonus/arm/stiffness") {
    const m = decodeStiffness(bytes);
    m.receive_ns = timestamp.toString();
    m.encapsulation = Array.from(bytes.subarray(0, 4));
    result.stiffness.push(m);
  } else if (topic === "/tonus/viz/scene") {
    const scene = JSON.parse(new TextDecoder().decode(bytes));
    const arm = scene.entities.find((e) => e.id === "arm");
    const stiff = scene.entities.find((e) => e.id === "stiffness");
    result.scenes.push({
      stamp: arm.timestamp, points: arm.lines[0].points,
      ellipsoid: stiff.spheres.length ? stiff.spheres[0] : null,
      damping: scene.entities.some((e) => e.id === "damping"),
    });
  }
});

function finish() {
  fs.writeFileSync(outFile, JSON.stringify(result));
  process.exit(0);
}
process.on("SIGTERM", finish);
process.on("SIGINT", finish);
