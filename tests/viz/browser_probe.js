// Drives headless Chromium for the tonus-viz test over the Chrome DevTools Protocol (Node's
// WebSocket, node --experimental-websocket; no npm package):
//   node --experimental-websocket browser_probe.js CHROMIUM URL WORK_DIR
// Opens URL, writes WORK_DIR/page_ready once the page subscribed, waits for WORK_DIR/stop, then
// writes the page's state (window.tonusViz and the values its DOM shows) to WORK_DIR/page.json
// and a screenshot to WORK_DIR/page.png, and exits 0 (non-zero with a message on failure).
"use strict";
const fs = require("fs");
const path = require("path");
const { spawn } = require("child_process");

const [chromium, url, work] = process.argv.slice(2);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const profile = fs.mkdtempSync(path.join(work, "chromium-profile-"));
const browser = spawn(chromium, ["--headless=new", "--no-sandbox", "--disable-gpu",
  "--no-first-run", "--no-default-browser-check", "--disable-extensions",
  "--remote-debugging-port=0", "--remote-debugging-address=127.0.0.1",
  "--user-data-dir=" + profile, "--window-size=1300,900", url], { stdio: ["ignore", "ignore", "pipe"] });
let stderr = "";
const devtools = new Promise((resolve) => {
  browser.stderr.on("data", (d) => {
    stderr += d;
    const m = /DevTools listening on ws:\/\/127\.0\.0\.1:(\d+)\//.exec(stderr);
    if (m) resolve(Number(m[1]));
  });
});
function fail(message) {
  console.error("browser_probe: " + message + "\n--- chromium stderr (tail)\n" + stderr.slice(-3000));
  browser.kill("SIGKILL");
  process.exit(1);
}
setTimeout(() => fail("timed out after 400 s"), 400000).unref();

async function main() {
  const port = await Promise.race([devtools, sleep(60000).then(() => 0)]);
  if (!port) fail("chromium printed no DevTools port in 60 s");
  let page = null;
  for (let i = 0; i < 100 && !page; ++i) {
    const list = await (await fetch("http://127.0.0.1:" + port + "/json/list")).json();
    page = list.find((t) => t.type === "page" && t.url.startsWith(url));
    if (!page) await sleep(200);
  }
  if (!page) fail("no page target for " + url);
  const ws = new WebSocket(page.webSocketDebuggerUrl);
  await new Promise((resolve, reject) => { ws.onopen = resolve; ws.onerror = reject; });
  let next = 1;
  const pending = new Map();
  ws.onmessage = (e) => {
    const m = JSON.parse(e.data);
    if (m.id && pending.has(m.id)) { pending.get(m.id)(m); pending.delete(m.id); }
  };
  const call = (method, params) => new Promise((resolve) => {
    const id = next++;
    pending.set(id, resolve);
    ws.send(JSON.stringify({ id, method, params: params || {} }));
  });
  const evaluate = async (expression) => {
    const r = await call("Runtime.evaluate", { expression, returnByValue: true });
    if (r.error || r.result.exceptionDetails) return undefined;
    return r.result.result.value;
  };
  for (let i = 0; i < 600; ++i) {
    if (await evaluate("window.tonusViz && window.tonusViz.subscribed === true")) break;
    await sleep(100);
  }
  if (!(await evaluate("window.tonusViz && window.tonusViz.subscribed === true")))
    fail("the page did not subscribe within 60 s");
  fs.writeFileSync(path.join(work, "page_ready"), "subscribed\n");
  while (!fs.existsSync(path.join(work, "stop"))) await sleep(100);
  await sleep(500);  // a few animation frames: the last samples are drawn
  const state = await evaluate(`JSON.stringify({
    tonusViz: window.tonusViz,
    shown: { samples: document.getElementById("samples").textContent,
             p: document.getElementById("p").textContent,
             kxx: document.getElementById("kxx").textContent,
             kyy: document.getElementById("kyy").textContent,
             mode: document.getElementById("mode").textContent,
             link0: document.getElementById("link0").textContent,
             link1: document.getElementById("link1").textContent,
             emg0: document.getElementById("emg0").textContent } })`);
  if (!state) fail("could not read the page's state");
  fs.writeFileSync(path.join(work, "page.json"), state);
  const shot = await call("Page.captureScreenshot", { format: "png" });
  if (!shot.result || !shot.result.data) fail("no screenshot");
  fs.writeFileSync(path.join(work, "page.png"), Buffer.from(shot.result.data, "base64"));
  ws.close();
  const exited = new Promise((resolve) => browser.once("exit", resolve));
  browser.kill("SIGTERM");
  await Promise.race([exited, sleep(10000)]);
  browser.kill("SIGKILL");
  try {
    fs.rmSync(profile, { recursive: true, force: true });
  } catch (e) {
    // A profile file still being written by a dying chromium: left for the run directory.
  }
  process.exit(0);
}
main().catch((e) => fail(String(e && e.stack ? e.stack : e)));
