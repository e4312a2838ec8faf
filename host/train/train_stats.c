#include "train_stats.h"

double stats_window_mean(const double *v, int n, int window)
{
    if (n <= 0)
        return 0.0;
    int from = window >= n || window <= 0 ? 0 : n - window;
    double s = 0.0;
    for (int i = from; i < n; i++)
        s += v[i];
    return s / (n - from);
}

int stats_first_at_or_above(const double *v, int n, double level)
{
    for (int i = 0; i < n; i++)
        if (v[i] >= level)
            return i;
    return -1;
}
