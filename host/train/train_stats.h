/* Small statistics over learning curves, shared by drl-train's summary and its tests. */
#ifndef TRAIN_STATS_H
#define TRAIN_STATS_H

/* Mean of the last `window` values of v[0..n-1] (all of them if window >= n). */
double stats_window_mean(const double *v, int n, int window);

/* Index of the first value >= level, or -1. */
int stats_first_at_or_above(const double *v, int n, double level);

#endif
