/* What the Cyclone DDS test peers (cyclone_tap.c, cyclone_intruder.c) share: the command line
 * "<domain> <out_dir> <duration_s>", stopping on SIGTERM/SIGINT, and event files a test waits
 * for (written to a temporary name and renamed, so a reader never sees half a file). */
#ifndef TONUS_TESTS_CYCLONE_PEER_H
#define TONUS_TESTS_CYCLONE_PEER_H

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>

#include "dds/dds.h"

static volatile sig_atomic_t g_peer_stop = 0;
static void peer_on_signal(int s) {
  (void)s;
  g_peer_stop = 1;
}

struct peer_args {
  dds_domainid_t domain;
  const char* out_dir;
  double duration_s; /* s, <= 0: until a signal */
};

/* Parses the command line (exit 2 with the usage when it is wrong) and installs the handlers. */
static struct peer_args peer_start(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s <domain> <out_dir> <duration_s>\n", argv[0]);
    exit(2);
  }
  signal(SIGTERM, peer_on_signal);
  signal(SIGINT, peer_on_signal);
  struct peer_args a = {(dds_domainid_t)atoi(argv[1]), argv[2], atof(argv[3])};
  return a;
}

/* Writes <dir>/<name> ("1\n") atomically. */
static void peer_touch(const char* dir, const char* name) {
  char tmp[1024], done[1024];
  snprintf(tmp, sizeof tmp, "%s/%s.tmp", dir, name);
  snprintf(done, sizeof done, "%s/%s", dir, name);
  FILE* f = fopen(tmp, "w");
  if (f) {
    fputs("1\n", f);
    fclose(f);
    rename(tmp, done);
  }
}

#endif
