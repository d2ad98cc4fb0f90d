"""The paper's numbers, quoted: Jeyaraj et al., "Evolutionary algorithms-based multi-objective
optimal mobile robot trajectory planning", Section 5 (Tables I, II, IV-X).  Nothing here is
computed from our runs."""
from __future__ import annotations

import numpy as np


#: Tables IV-VIII: F_max, F_min and each algorithm's compromise (F1 s, F2 "J", mu_avg as printed).
PAPER_AFMF = {
    "app1": {"F_max": (24.8, 105.6), "F_min": (20.7, 88.15), "nsga2": (22.4, 98.8, 0.4917),
             "hmode": (21.2, 93.4, 0.79575)},
    "app2": {"F_max": (136.5, 608.25), "F_min": (121.2, 538.4), "nsga2": (130.4, 581.8, 0.3887),
             "hmode": (124.6, 554.7, 0.77225)},
    "app3": {"F_max": (142.3, 636.35), "F_min": (126.5, 562.25), "nsga2": (135.8, 606.1, 0.4098),
             "hmode": (128.1, 569.5, 0.90045)},
    "app4": {"F_max": (43.8, 189.1), "F_min": (36.4, 158.8), "nsga2": (39.5, 171.75, 0.57685),
             "hmode": (37.4, 162.3, 0.8747)},
    "app5": {"F_max": (27.9, 118.5), "F_min": (20.2, 82.9), "nsga2": (24.4, 102.8, 0.44775),
             "hmode": (22.6, 94.7, 0.6784)},
}
PAPER_TABLE = {"app1": "IV", "app2": "V", "app3": "VI", "app4": "VII", "app5": "VIII"}

#: Table IX: (T_run, N_eval, AE, SSM, RNI, OO).
PAPER_IX = {
    "nsga2": {"app1": (2, 105, 0.019, 0.815, 0.23, 0.165), "app2": (2, 108, 0.0185, 0.824, 0.26, 0.176),
              "app3": (2, 112, 0.0178, 0.861, 0.22, 0.181), "app4": (2, 117, 0.017, 0.872, 0.21, 0.182),
              "app5": (2, 122, 0.0164, 0.804, 0.25, 0.179)},
    "hmode": {"app1": (2, 135, 0.0148, 0.973, 0.28, 0.0653), "app2": (2, 141, 0.0142, 0.981, 0.29, 0.0671),
              "app3": (2, 147, 0.0136, 0.984, 0.31, 0.0712), "app4": (2, 154, 0.0129, 0.986, 0.28, 0.0725),
              "app5": (2, 161, 0.0124, 0.978, 0.33, 0.0721)},
}
IX_KEYS = ("T_run", "N_eval", "AE", "SSM", "RNI", "OO")

#: Table X: optimal travel time (s), Patle et al.'s FL, ANN, ACO, MGA and the paper's two.
PAPER_X = {"app1": {"FL": 25.96, "ANN": 25.17, "ACO": 24.4, "MGA": 23.62, "NSGA-II": 22.4, "HMODE": 21.2},
           "app5": {"FL": 26.95, "ANN": 28.95, "ACO": 29.45, "MGA": 25.9, "NSGA-II": 24.4, "HMODE": 22.6}}

#: Table I: NSGA-II F1 on app1, rows mutation probability, columns crossover probability.
TABLE_I_CP = (0.5, 0.6, 0.7, 0.8, 0.9)
TABLE_I_MP = (0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1)
PAPER_I = {0.01: (22.6, 22.5, 22.4, 22.5, 22.6), 0.02: (22.6, 22.5, 22.5, 22.6, 22.6),
           0.03: (22.7, 22.6, 22.5, 22.6, 22.6), 0.04: (22.7, 22.6, 22.5, 22.6, 22.7),
           0.05: (22.8, 22.6, 22.5, 22.6, 22.7), 0.06: (22.9, 22.7, 22.5, 22.7, 22.7),
           0.07: (23.0, 22.7, 22.5, 22.7, 22.7), 0.08: (23.1, 22.7, 22.6, 22.7, 22.7),
           0.09: (23.1, 22.7, 22.6, 22.7, 22.8), 0.1: (23.1, 22.8, 22.6, 22.7, 22.8)}
#: Table II: HMODE F1 on app1 against the crossover constant CR.
PAPER_II = {0.1: 25.4, 0.15: 24.5, 0.2: 23.2, 0.25: 23.1, 0.3: 22.8, 0.35: 22.6, 0.4: 22.3, 0.45: 21.8,
            0.5: 21.8, 0.55: 21.8, 0.6: 21.7, 0.65: 21.7, 0.7: 21.5, 0.75: 21.4, 0.8: 21.4, 0.85: 21.3,
            0.9: 21.3, 0.95: 21.2}


def eq23(paper: dict, alg: str) -> float:
    """mu_avg recomputed with eq. 23 from the paper's own printed F_min, F_max and compromise."""
    lo, hi, F = np.array(paper["F_min"]), np.array(paper["F_max"]), np.array(paper[alg][:2])
    return float(np.mean((hi - F) / (hi - lo)))
