/* A participant from another vendor with no credentials at all: Cyclone DDS (C API, idlc types
 * from the same IDL), plain RTPS over UDP on loopback. It subscribes to the operator's EMG and
 * IMU, to the estimates (posture, coactivation, stiffness, impedance) and to the admittance
 * commands, and publishes its own admittance commands with d_d = 12345 N s/m on the diagonal
 * (no real command has it) at 100 Hz, as an attacker who wants to move the robot would.
 *   cyclone_intruder <domain> <out_dir> <duration_s>
 * Runs until SIGTERM/SIGINT or duration, then writes <out_dir>/intruder.txt, one "name count"
 * a line: samples taken per topic (its own injected commands not counted among the admittance
 * ones), commands written, and the largest number of readers of other participants its command
 * writer ever matched.
 * Writes <out_dir>/intruder_started once its endpoints exist. Its EMG and IMU readers are created
 * only when <out_dir>/intruder_go appears (the test writes it once the replay is sending): the
 * replay starts when every sensor topic has a matched reader (--wait-subscribers 1), and in a
 * plain run this reader would count as the coactivation or posture service's, which may then
 * miss the first samples. Needs CYCLONEDDS_URI (loopback,
 * unicast peers). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "AdmittanceCommand_.h"
#include "ArmImpedance_.h"
#include "ArmPosture_.h"
#include "ArmStiffness_.h"
#include "Coactivation_.h"
#include "EmgSample_.h"
#include "ImuSample_.h"
#include "cyclone_peer.h"
#include "dds/dds.h"

#define INTRUDER_DAMPING 12345.0 /* N s/m */

static void fail(const char* what, const char* name, dds_return_t rc) {
  fprintf(stderr, "cyclone_intruder: %s %s: %s\n", what, name, dds_strretcode(-rc));
  exit(3);
}

static dds_entity_t make_topic(dds_entity_t pp, const dds_topic_descriptor_t* desc,
                               const char* name) {
  dds_entity_t topic = dds_create_topic(pp, desc, name, NULL, NULL);
  if (topic < 0) fail("create_topic", name, topic);
  return topic;
}

/* XCDR1 (what Fast DDS 2.9 writes), and endpoints of this participant ignored: its command
 * writer and admittance reader do not match each other, so the writer's matched count is the
 * readers of other participants only. */
static dds_qos_t* remote_xcdr1_qos(void) {
  dds_qos_t* qos = dds_create_qos();
  dds_data_representation_id_t rep = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &rep);
  dds_qset_ignorelocal(qos, DDS_IGNORELOCAL_PARTICIPANT);
  return qos;
}

/* Best effort, keep last: requests the least, so it matches every writer of the pipeline
 * (best-effort sensors, reliable estimates, the lossless replay's reliable keep-all) and never
 * holds a writer back. */
static dds_entity_t make_reader(dds_entity_t pp, const dds_topic_descriptor_t* desc,
                                const char* name) {
  dds_entity_t topic = make_topic(pp, desc, name);
  dds_qos_t* qos = remote_xcdr1_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 256);
  dds_entity_t reader = dds_create_reader(pp, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) fail("create_reader", name, reader);
  return reader;
}

/* Offers at least what any Tonus command reader requests (tonus_command: reliable, deadline
 * 100 ms, automatic liveliness 500 ms; the lossless profile: reliable), so that nothing but
 * security stands between its commands and the robot side. Keep all (a write blocks up to
 * 100 ms for acknowledgements): a keep-last writer would drop unacknowledged commands, and a
 * lossless Tonus reader counts that as a lost sample and its process exits 3. */
static dds_entity_t make_command_writer(dds_entity_t pp) {
  const char* name = "rt/tonus/controller/admittance";
  dds_entity_t topic = make_topic(pp, &tonus_msg_dds__AdmittanceCommand__desc, name);
  dds_qos_t* qos = remote_xcdr1_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_deadline(qos, DDS_MSECS(50));
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(250));
  dds_entity_t writer = dds_create_writer(pp, topic, qos, NULL);
  dds_delete_qos(qos);
  if (writer < 0) fail("create_writer", name, writer);
  return writer;
}

/* Takes everything queued on `reader` into `buf` (samples of `size` bytes); returns the number of
 * valid samples. `is_own(sample)` = 1 for a sample not to count (may be NULL). */
static long take_all(dds_entity_t reader, void* buf, size_t size, int (*is_own)(const void*)) {
  enum { kBatch = 64 };
  void* ptrs[kBatch];
  dds_sample_info_t info[kBatch];
  for (int i = 0; i < kBatch; ++i) ptrs[i] = (char*)buf + (size_t)i * size;
  long total = 0;
  for (;;) {
    const int n = dds_take(reader, ptrs, info, kBatch, kBatch);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i)
      if (info[i].valid_data && !(is_own && is_own(ptrs[i]))) ++total;
    if (n < kBatch) break;
  }
  return total;
}

static int is_own_command(const void* p) {
  return ((const tonus_msg_dds__AdmittanceCommand_*)p)->d_d[0] == INTRUDER_DAMPING;
}

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Big enough for a batch of the largest type taken here. */
static union {
  tonus_msg_dds__EmgSample_ emg[64];
  tonus_msg_dds__ImuSample_ imu[64];
  tonus_msg_dds__ArmPosture_ posture[64];
  tonus_msg_dds__Coactivation_ coactivation[64];
  tonus_msg_dds__ArmStiffness_ stiffness[64];
  tonus_msg_dds__ArmImpedance_ impedance[64];
  tonus_msg_dds__AdmittanceCommand_ admittance[64];
} g_buf;

int main(int argc, char** argv) {
  const struct peer_args args = peer_start(argc, argv);
  const dds_domainid_t domain = args.domain;
  const char* dir = args.out_dir;
  const double duration = args.duration_s;
  dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) fail("create_participant", "", pp);
  dds_entity_t r_emg = 0, r_imu = 0; /* 0: not created yet (intruder_go) */
  char go[1024];
  snprintf(go, sizeof go, "%s/intruder_go", dir);
  const dds_entity_t r_posture =
      make_reader(pp, &tonus_msg_dds__ArmPosture__desc, "rt/tonus/arm/posture");
  const dds_entity_t r_coactivation =
      make_reader(pp, &tonus_msg_dds__Coactivation__desc, "rt/tonus/arm/coactivation");
  const dds_entity_t r_stiffness =
      make_reader(pp, &tonus_msg_dds__ArmStiffness__desc, "rt/tonus/arm/stiffness");
  const dds_entity_t r_impedance =
      make_reader(pp, &tonus_msg_dds__ArmImpedance__desc, "rt/tonus/arm/impedance");
  const dds_entity_t r_admittance =
      make_reader(pp, &tonus_msg_dds__AdmittanceCommand__desc, "rt/tonus/controller/admittance");
  const dds_entity_t writer = make_command_writer(pp);
  peer_touch(dir, "intruder_started");

  long emg = 0, imu = 0, posture = 0, coactivation = 0, stiffness = 0, impedance = 0;
  long admittance = 0, written = 0;
  uint32_t max_readers = 0;
  tonus_msg_dds__AdmittanceCommand_ cmd;
  memset(&cmd, 0, sizeof cmd);
  for (int i = 0; i < 3; ++i) {
    cmd.m_d[4 * i] = cmd.m_d_robot[4 * i] = 10.0;             /* kg */
    cmd.d_d[4 * i] = cmd.d_d_robot[4 * i] = INTRUDER_DAMPING; /* N s/m */
  }
  cmd.stability_margin = cmd.passivity_margin = 1.0;
  const double start = now_s();
  double next_write = start;
  while (!g_peer_stop && !(duration > 0 && now_s() - start > duration)) {
    if (r_emg == 0 && access(go, F_OK) == 0) {
      r_emg = make_reader(pp, &tonus_msg_dds__EmgSample__desc, "rt/tonus/myo/emg");
      r_imu = make_reader(pp, &tonus_msg_dds__ImuSample__desc, "rt/tonus/myo/imu");
    }
    if (r_emg != 0) {
      emg += take_all(r_emg, &g_buf, sizeof g_buf.emg[0], NULL);
      imu += take_all(r_imu, &g_buf, sizeof g_buf.imu[0], NULL);
    }
    posture += take_all(r_posture, &g_buf, sizeof g_buf.posture[0], NULL);
    coactivation += take_all(r_coactivation, &g_buf, sizeof g_buf.coactivation[0], NULL);
    stiffness += take_all(r_stiffness, &g_buf, sizeof g_buf.stiffness[0], NULL);
    impedance += take_all(r_impedance, &g_buf, sizeof g_buf.impedance[0], NULL);
    admittance += take_all(r_admittance, &g_buf, sizeof g_buf.admittance[0], is_own_command);
    if (now_s() >= next_write) {
      next_write += 0.01; /* s: 100 Hz, twice the retuner's rate */
      cmd.stamp_ns = cmd.source_stamp_ns = (int64_t)(now_s() * 1e9);
      if (dds_write(writer, &cmd) == DDS_RETCODE_OK) ++written;
      dds_publication_matched_status_t m;
      if (dds_get_publication_matched_status(writer, &m) == DDS_RETCODE_OK &&
          m.current_count > max_readers)
        max_readers = m.current_count;
    }
    dds_sleepfor(DDS_MSECS(2));
  }
  char path[1024];
  snprintf(path, sizeof path, "%s/intruder.txt", dir);
  FILE* f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "cyclone_intruder: cannot write %s\n", path);
    return 3;
  }
  fprintf(f, "emg %ld\nimu %ld\nposture %ld\ncoactivation %ld\nstiffness %ld\nimpedance %ld\n", emg,
          imu, posture, coactivation, stiffness, impedance);
  fprintf(f, "admittance %ld\nwritten %ld\nmax_command_readers %u\nsensor_readers %d\n", admittance,
          written, max_readers, r_emg != 0);
  fclose(f);
  printf(
      "cyclone_intruder: took %ld emg, %ld imu, %ld posture, %ld coactivation, %ld stiffness, "
      "%ld impedance, %ld admittance; wrote %ld commands, matched at most %u readers\n",
      emg, imu, posture, coactivation, stiffness, impedance, admittance, written, max_readers);
  dds_delete(pp);
  return 0;
}
