/* Cross-vendor test peer: a Cyclone DDS (C API, idlc types) subscriber of rt/tonus/arm/stiffness,
 * published by Fast DDS (dds_test_peer --role pub). Checks that N samples arrive with the values
 * of StiffnessSample(i), recomputed here independently of the C++ code.
 *   dds_cyclone_sub <domain> <count> <timeout_s> [late]
 * late: the reader joins a running lossless stream (tonus_replay_lossless): it may start at any
 * sample k > 0 but must then get k, k+1, ..., count-1 with no hole (reliable, keep all).
 * Needs CYCLONEDDS_URI pointing at loopback with unicast peers (the ctest sets it). Exit 0 =
 * pass. Type name: the idlc descriptor registers "tonus::msg::dds_::ArmStiffness_", the name
 * Fast DDS announces, so the endpoints match; data representation XCDR1 on both sides. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ArmStiffness_.h"
#include "dds/dds.h"

static int check(const tonus_msg_dds__ArmStiffness_* m, int i) {
  int bad = 0, j;
  if (m->stamp_ns != 1000000LL * (i + 1)) bad++;
  if (m->source_stamp_ns != 1000000LL * (i + 1) - 500) bad++;
  for (j = 0; j < 9; ++j)
    if (m->k[j] != 100.0 * (i + 1) + j + 0.25) bad++;
  if (m->has_6x6 != ((i % 2) == 1)) bad++;
  for (j = 0; j < 36; ++j)
    if (m->k6[j] != -0.5 * j + i) bad++;
  if (m->c != 1.0 + 0.01 * i) bad++;
  if (m->p != 0.1 * i) bad++;
  if (m->manipulability != 0.001 * (i + 1)) bad++;
  if (m->method != (uint8_t)(i % 2)) bad++;
  if (!m->valid) bad++;
  if (m->degraded != ((i % 3) == 0)) bad++;
  return bad;
}

int main(int argc, char** argv) {
  if (argc != 4 && !(argc == 5 && strcmp(argv[4], "late") == 0)) {
    fprintf(stderr, "usage: %s <domain> <count> <timeout_s> [late]\n", argv[0]);
    return 2;
  }
  const int late = argc == 5;
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const int count = atoi(argv[2]);
  const double timeout_s = atof(argv[3]);
  dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "cyclone: dds_create_participant: %s\n", dds_strretcode(-pp));
    return 3;
  }
  dds_entity_t topic = dds_create_topic(pp, &tonus_msg_dds__ArmStiffness__desc,
                                        "rt/tonus/arm/stiffness", NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "cyclone: dds_create_topic: %s\n", dds_strretcode(-topic));
    return 3;
  }
  /* Requested QoS compatible with tonus_estimate (reliable, keep last 10; deadline and
   * liveliness left at infinite, which any offered value satisfies). XCDR1 only: what Fast DDS
   * 2.9 writes. */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  if (late)
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0); /* compatible with the keep-all writer */
  else
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 64);
  dds_data_representation_id_t rep = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &rep);
  dds_entity_t reader = dds_create_reader(pp, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, "cyclone: dds_create_reader: %s\n", dds_strretcode(-reader));
    return 3;
  }
  printf("cyclone: ready, type %s\n", tonus_msg_dds__ArmStiffness__desc.m_typename);
  fflush(stdout);

  tonus_msg_dds__ArmStiffness_ samples[16];
  void* ptrs[16];
  dds_sample_info_t infos[16];
  int received = 0, wrong = 0, k;
  int first = -1, next = 0, holes = 0; /* late: first index, next expected index */
  for (k = 0; k < 16; ++k) ptrs[k] = &samples[k];
  const dds_time_t end = dds_time() + (dds_time_t)(timeout_s * 1e9);
  while ((late ? next < count : received < count) && dds_time() < end) {
    const dds_return_t n = dds_take(reader, ptrs, infos, 16, 16);
    if (n < 0) {
      fprintf(stderr, "cyclone: dds_take: %s\n", dds_strretcode(-n));
      return 3;
    }
    for (k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      int index = received;
      if (late) {
        index = (int)(samples[k].stamp_ns / 1000000LL) - 1; /* stamp of StiffnessSample(i) */
        if (first < 0) first = next = index;
        if (index != next) {
          ++holes;
          fprintf(stderr, "cyclone: hole: got sample %d after %d\n", index, next - 1);
        }
        next = index + 1;
      }
      const int bad = check(&samples[k], index);
      if (bad) {
        ++wrong;
        fprintf(stderr, "cyclone: sample %d: %d fields differ (stamp %lld)\n", received, bad,
                (long long)samples[k].stamp_ns);
      }
      if (received == 0 || received == count - 1)
        printf("cyclone: sample %d stamp %lld k[0] %.2f k6[35] %.2f c %.2f degraded %d\n", received,
               (long long)samples[k].stamp_ns, samples[k].k[0], samples[k].k6[35], samples[k].c,
               samples[k].degraded);
      ++received;
    }
    if (n == 0) dds_sleepfor(DDS_MSECS(5));
  }
  printf("cyclone: received %d (want %d), wrong %d\n", received, count, wrong);
  dds_delete(pp);
  if (late) {
    printf("cyclone: late joiner: first sample %d, last %d, holes %d\n", first, next - 1, holes);
    if (first <= 0) fprintf(stderr, "cyclone: the late reader was not late (first %d)\n", first);
    return (first > 0 && next == count && holes == 0 && wrong == 0) ? 0 : 1;
  }
  return (received == count && wrong == 0) ? 0 : 1;
}
