# tonus-record configuration (every field optional; these are the defaults). Flags override.
# Meant for deploy/config/record.yaml (the lead places shipped configs there).
duration_s: 0.0        # s of wall-clock time to record; 0 = until SIGINT/SIGTERM
queue_capacity: 4096   # per-topic subscriber queue [samples]; under --lossless a full queue
                       # pushes back on the writers instead of dropping
bag:
  messages_per_transaction: 1000  # one SQLite COMMIT per this many messages
  synchronous: false              # false: PRAGMA synchronous=OFF (fast; a crash can lose the
                                  # last transaction); true: SQLite defaults
