"""The paper's numbers and the schemes' names, colours and order, for every table and figure.

PAPER holds Leottau et al. 2016's Tables 2 and 3 (and section 4.2's times to threshold), by
problem and scheme; the coordinated DRL schemes are beyond the paper and carry a label only.
"""
from __future__ import annotations

# The paper's numbers (Leottau et al. 2016, Tables 2 and 3), by problem and scheme.
PAPER = {
    "mcar3d": {
        "threshold": -240.91,
        "drl": dict(label="DRL", params="alpha 0.2, lambda 0.95, epsilon 0.06", final=-205.49,
                    ttt=71, cells=17496, hours=0.62, steps=119.8e3),
        "crl5": dict(label="CRL-5a", params="alpha 0.25, lambda 0.95, epsilon 0.06",
                     final=-221.47, final_se=4.57, ttt=146, cells=None, hours=None,
                     steps=148.5e3),
        "crl9": dict(label="CRL-9a", params="alpha 0.2, lambda 0.95, epsilon 0.06",
                     final=-240.91, ttt=195, cells=26244, hours=0.97, steps=205.3e3),
    },
    "ballpush": {
        "threshold": 37.98,
        "drl": dict(label="DRL", params="alpha 0.3, lambda 0.9, tau0 1, dec 10", final=75.28,
                    ttt=441, cells=6250, hours=0.36, real=68.57),
        "crl": dict(label="CRL", params="alpha 0.5, lambda 0.9, tau0 2, dec 7", final=62.15,
                    ttt=None, cells=9375, hours=0.34, real=57.14),
    },
}
ORDER = {"mcar3d": ["drl", "drl-ca", "drl-ca-inc", "drl-lenient", "crl5", "crl9"],
         "ballpush": ["drl", "drl-ca", "drl-ca-inc", "drl-lenient", "crl"]}
COLOURS = {"drl": "tab:blue", "crl5": "tab:orange", "crl9": "tab:green", "crl": "tab:red",
           "drl-ca": "tab:purple", "drl-ca-inc": "tab:brown", "drl-lenient": "tab:cyan"}
# The coordinated DRL schemes (beyond the paper; no paper values).
for _p in ("mcar3d", "ballpush"):
    PAPER[_p].update({"drl-ca": dict(label="DRL-CA"), "drl-ca-inc": dict(label="DRL-CA-Inc"),
                      "drl-lenient": dict(label="DRL-Lenient")})


def label(problem, scheme):
    return PAPER.get(problem, {}).get(scheme, {}).get("label", scheme)
