/* One writer per experiment folder, and finishing an experiment that was killed or
 * interrupted (drl-train --resume DIR).
 *
 * The lock: drl-train holds an exclusive flock(2) on the experiment folder itself for the
 * whole training; a second drl-train on the same folder (with --overwrite or --resume too)
 * is refused at once. The lock goes with the process, however it ends (kill -9 included), so
 * a stale lock never blocks a later run.
 *
 * Resume: the runs a killed training finished are those its manifest lists, in run order
 * from run 0 (runs are recorded in run order, the log before the manifest). Their records are
 * read back from the log, whose tail after the last of them (a run written to the log but not
 * yet to the manifest, or a record cut short by the kill) is cut off; the remaining runs are
 * trained and appended. Runs are independent and seeded from (seed, run), so the records and
 * policies are bit for bit those of an uninterrupted training (all but the wall-clock stamps
 * and measured times). */
#ifndef TRAIN_RESUME_H
#define TRAIN_RESUME_H

#include <stddef.h>

#include "problem.h"
#include "run_pool.h"

/* Takes the lock on folder dir (which must exist). Returns the lock's descriptor (kept open
 * until exit), or -1 with a message in err: "another drl-train is writing DIR" when it is
 * held. */
int resume_lock_dir(const char *dir, char *err, size_t nerr);

/* The command a manifest recorded (its "command" array) and its status ("running",
 * "interrupted", "complete", "failed"). Returns argc (>= 1) with a malloc'd argv (one block;
 * free(*argv) frees all), or -1 with a message in err. */
int resume_read_command(const char *manifest_path, char ***argv, char *status, size_t nstatus,
                        char *err, size_t nerr);

/* How many runs, from run 0 on, the manifest lists as finished with their policy saved and
 * whose policy file exists (they are kept; the others are trained again). -1 with a message
 * in err if the manifest cannot be read or its configuration hash is not config_hash (the
 * command now configures something else than it did: another code version). */
int resume_finished_runs(const char *manifest_path, const char *policy_dir,
                         const train_config_t *cfg, const char *config_hash, char *err,
                         size_t nerr);

/* Removes the temporary files a killed writer can leave (".NAME.XXXXXX" of an atomic write
 * of a .qtab or of the manifest) in folder dir. Returns how many went. */
int resume_remove_temporaries(const char *dir);

/* Reads runs 0..n-1 back from the log at log_path into the pool's restored slots (episode
 * records, paper index, stamps, environment steps, wall time, seed), checking that each
 * run's records are complete and belong to this configuration (run number, seed, episode
 * count), and cuts the log after the n-th run record; *events is how many events it keeps, and
 * what was cut is said in note ("" if nothing: "cut 1234 bytes at offset 5678 (2 whole
 * records of a run the manifest did not list, and 37 bytes of a record cut short)").
 * Returns 0, or -1 with a message in err (the log is left as it was; a log that ends or turns
 * unreadable before the n-th run says at which offset, after how many records). */
int resume_restore_runs(const char *log_path, const train_config_t *cfg, run_pool_t *pool,
                        int n, long *events, char *note, size_t nnote, char *err, size_t nerr);

#endif
