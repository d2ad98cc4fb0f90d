"""The reproduction's report: the markdown tables next to the paper's values, the discussion of each
claim and of the paper's inconsistencies, the header facts, and the whole ``REPORT.md`` text."""
from __future__ import annotations

import datetime
import os
from pathlib import Path
import platform
import subprocess

import numpy as np

from wmr_pymoo.experiments.reproduction.analysis import CLAIMS, afmf_rows, claim_check, ix_stats, median_over
from wmr_pymoo.experiments.reproduction.figures import FIG_FRONTS, FIG_PATHS
from wmr_pymoo.experiments.reproduction.paper import (IX_KEYS, PAPER_AFMF, PAPER_I, PAPER_II, PAPER_IX, PAPER_TABLE,
                                                      PAPER_X, TABLE_I_CP, TABLE_I_MP, eq23)
from wmr_pymoo.experiments.reproduction.runs import ALGOS, LABEL, Settings
from wmr_pymoo.experiments.statistics import summary
from wmr_pymoo.indicators.reference import SOURCE


def _fmt(x, digits=4) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


def _cell(st: dict, digits=4) -> str:
    """'median (min–max)' of a stats dict."""
    if st["n"] == 0:
        return "n/a"
    if st["n"] == 1 or st["min"] == st["max"]:
        return _fmt(st["median"], digits)
    return f"{_fmt(st['median'], digits)} ({_fmt(st['min'], digits)}–{_fmt(st['max'], digits)})"


def table_afmf(a: dict) -> list:
    """Markdown of Table IV-VIII for one application."""
    app, P, rows = a["app"], PAPER_AFMF[a["app"]], afmf_rows(a)
    n = {g: sum(g in p for p in a["pairs"].values()) for g in ALGOS}
    lines = [f"### Table {PAPER_TABLE[app]}: {app}", "",
             f"Seeds with a feasible front: NSGA-II {n['nsga2']}/{len(a['seeds'])}, "
             f"HMODE {n['hmode']}/{len(a['seeds'])}.", "",
             "| row | F1 (s) ours | F1 paper | F2 ours | F2 paper | mu_avg ours | mu_avg paper | eq. 23 on paper's values |",
             "|---|---|---|---|---|---|---|---|"]
    for key in ("F_max", "F_min"):
        lines.append(f"| {key} | {_cell(rows[key][0])} | {P[key][0]} | {_cell(rows[key][1])} | {P[key][1]} | | | |")
    for g in ALGOS:
        r = rows[g]
        lines.append(f"| {LABEL[g]} | {_cell(r[0])} | {P[g][0]} | {_cell(r[1])} | {P[g][1]} | {_cell(r[2])} | "
                     f"{P[g][2]} | {eq23(P, g):.4f} |")
    return lines + [""]


def table_ix(analyses: list) -> list:
    """Markdown of Table IX with HV, IGD+ and the front size added."""
    lines = ["| algorithm | app | T_run (s) | N_eval ours | N_eval paper | AE ours (s) | AE paper | SSM ours | "
             "SSM paper | RNI ours | RNI paper | OO ours | OO paper | HV | IGD+ | front size |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for g in ALGOS:
        for a in analyses:
            s, p = ix_stats(a, g), dict(zip(IX_KEYS, PAPER_IX[g][a["app"]]))
            lines.append(f"| {LABEL[g]} | {a['app']} | {_fmt(s['T_run']['median'])} | {_cell(s['N_eval'], 5)} | "
                         f"{p['N_eval']} | {_cell(s['AE'], 3)} | {p['AE']} | {_cell(s['SSM'], 3)} | {p['SSM']} | "
                         f"{_cell(s['RNI'], 3)} | {p['RNI']} | {_cell(s['OO'], 3)} | {p['OO']} | "
                         f"{_cell(s['HV'], 4)} | {_cell(s['IGD+'], 3)} | {_cell(s['N_front'], 3)} |")
    return lines + [""]


def table_timing(analyses: list) -> list:
    """Measured times behind OO and AE, and the check T_run > T_1stgen."""
    lines = ["| algorithm | app | T_total (s) | T_PFP (s) | effort run: T_1stgen (s) | actual elapsed (s) | "
             "T_run > T_1stgen |", "|---|---|---|---|---|---|---|"]
    for g in ALGOS:
        for a in analyses:
            s = ix_stats(a, g)
            ok = all(e["t_run_exceeds_first_gen"] for e in a["effort"][g])
            lines.append(f"| {LABEL[g]} | {a['app']} | {_cell(s['T_total'], 3)} | {_cell(s['T_PFP'], 3)} | "
                         f"{_cell(s['T_1stgen'], 3)} | {_cell(s['elapsed'], 3)} | "
                         f"{'yes, every seed' if ok else 'NO (AE not computed for those seeds)'} |")
    return lines + [""]


def table_x(analyses: list) -> list:
    """Markdown of Table X for app1 and app5 (when they were run)."""
    lines = ["| app | FL | ANN | ACO | MGA | NSGA-II paper | HMODE paper | NSGA-II ours: compromise F1 | "
             "HMODE ours: compromise F1 | NSGA-II ours: min F1, best seed | HMODE ours: min F1, best seed |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for a in analyses:
        if a["app"] not in PAPER_X:
            continue
        P, m = PAPER_X[a["app"]], a["metrics"]
        c = {g: _cell(summary([x["F1_compromise"] for x in m[g]])) for g in ALGOS}
        lo = {g: _fmt(summary([x["min_F1"] for x in m[g]])["min"]) for g in ALGOS}
        lines.append(f"| {a['app']} | {P['FL']} | {P['ANN']} | {P['ACO']} | {P['MGA']} | {P['NSGA-II']} | "
                     f"{P['HMODE']} | {c['nsga2']} | {c['hmode']} | {lo['nsga2']} | {lo['hmode']} |")
    return lines + [""]


def _param_stat(cells: dict, key, which="min_F1") -> dict:
    return summary([c[which] for c in cells.get(key, [])])


def table_i(cells: dict) -> list:
    """Table I: NSGA-II min F1 on app1 (median over seeds), ours / paper per cell."""
    lines = ["| MP \\ CP | " + " | ".join(str(c) for c in TABLE_I_CP) + " |", "|---" * (len(TABLE_I_CP) + 1) + "|"]
    for mp in TABLE_I_MP:
        row = [f"{_fmt(_param_stat(cells, ('nsga2', ('cp', cp), ('mp', mp)))['median'])} / {p}"
               for cp, p in zip(TABLE_I_CP, PAPER_I[mp])]
        lines.append(f"| {mp} | " + " | ".join(row) + " |")
    return lines + [""]


def table_ii(cells: dict) -> list:
    """Table II: HMODE min F1 on app1 (median over seeds) against CR, ours / paper."""
    lines = ["| CR | min F1 ours (median; min–max) | compromise F1 ours (median) | F1 paper |", "|---|---|---|---|"]
    for cr, p in PAPER_II.items():
        key = ("hmode", ("CR", cr))
        lines.append(f"| {cr} | {_cell(_param_stat(cells, key))} | "
                     f"{_fmt(_param_stat(cells, key, 'F1_compromise')['median'])} | {p} |")
    return lines + [""]


def discussion(analyses: list) -> list:
    """The claims table (generated) and the paper's inconsistencies."""
    lines = ["| paper's claim: HMODE better on | where | apps with HMODE's median better | seed pairs with "
             "HMODE better | verdict from our runs |", "|---|---|---|---|---|"]
    for name, key, higher, where in CLAIMS:
        c = claim_check(analyses, key, higher)
        lines.append(f"| {name} | {where} | {c['apps_better']}/{c['n_apps']} | {c['pairs_better']}/{c['pairs']} | "
                     f"{c['verdict']} |")
    return lines + [""] + observations(analyses) + [""] + _inconsistencies()


def observations(analyses: list) -> list:
    """Data-driven remarks that qualify the verdicts above (medians over all apps and seeds)."""
    med = {(g, k): median_over(analyses, g, k) for g in ALGOS for k in ("n_front", "ssm", "oo", "hv", "rni")}
    ae = {g: median_over(analyses, g, "ae", "effort") for g in ALGOS}
    return [
        "What qualifies these verdicts (medians over all applications and seeds):",
        "",
        f"* **Front size.** NSGA-II ends with {med[('nsga2', 'n_front')]:.0f} feasible non-dominated solutions, "
        f"HMODE with {med[('hmode', 'n_front')]:.0f}; RNI {med[('nsga2', 'rni')]:.2f} against "
        f"{med[('hmode', 'rni')]:.2f}. SSM (Deb's Δ) measures evenness and reach of the extremes, not how many "
        f"points there are or how good they are: HMODE's SSM is {_cmp(med, 'ssm')} "
        f"({med[('hmode', 'ssm')]:.3f} against {med[('nsga2', 'ssm')]:.3f}) and its HV {_cmp(med, 'hv')} "
        f"({med[('hmode', 'hv')]:.3f} against {med[('nsga2', 'hv')]:.3f}); read them together.",
        f"* **Cost.** OO {med[('hmode', 'oo')]:.3f} (HMODE) against {med[('nsga2', 'oo')]:.3f} (NSGA-II) and AE "
        f"{ae['hmode']:.3g} against {ae['nsga2']:.3g} s per evaluation: HMODE's mating is cheaper per "
        "generation than NSGA-II's tournament and duplicate elimination (`docs/hmode.md`), so it does more "
        "evaluations in the same time. These two are timing measurements, sensitive to machine load.",
        f"* **Convergence.** With the paper's CR = 0.95 and 100 generations HMODE's median HV is {_cmp(med, 'hv')} "
        "than NSGA-II's (see also IGD+ and the compromise travel times above); `docs/hmode.md` found the paper "
        "preset behind pymoo's NSGA-II on ZDT1-3 at this budget too. Nothing was tuned here.",
    ]


def _cmp(med: dict, key: str) -> str:
    h, n = med[("hmode", key)], med[("nsga2", key)]
    return "lower" if h < n else "higher" if h > n else "equal"


def _f2_ratio_text() -> str:
    worst = max((P[g][1] / (2 * P[g][0]), app, g) for app, P in PAPER_AFMF.items() for g in ALGOS)
    best = min(P[g][1] / (2 * P[g][0]) for P in PAPER_AFMF.values() for g in ALGOS)
    return (f"every compromise in Tables IV–VIII has F2 / (2 F1) between {best:.2f} and {worst[0]:.2f} "
            f"(the highest: {worst[1]}, {LABEL[worst[2]]})")


def _inconsistencies() -> list:
    P1 = PAPER_AFMF["app1"]
    return [
        "Where the paper is inconsistent with itself (these are facts about the paper, not about our runs):",
        "",
        "* **SSM direction.** Section 4.3 says a *low* SSM means a good spread and the text after Table IX "
        "says HMODE gives the *minimum* SSM, yet Table IX prints HMODE 0.973–0.986 against NSGA-II 0.804–0.872. "
        "We keep eq. 25 as written (lower is better) and judge the claim by that.",
        f"* **Table IV's mu_avg does not follow eq. 23.** From its own F_min, F_max and compromise rows eq. 23 "
        f"gives {eq23(P1, 'nsga2'):.4f} (NSGA-II) and {eq23(P1, 'hmode'):.4f} (HMODE) for the printed "
        f"{P1['nsga2'][2]} and {P1['hmode'][2]}; Tables V–VIII agree with eq. 23 to about 1e-4 (last column of "
        "each table above).",
        "* **F2 exceeds what the torque limit allows.** With |tau_r|, |tau_l| <= tau_max the integrand of F2 is "
        f"at most 2, so F2 <= 2 T; {_f2_ratio_text()}. The paper's F2 cannot be the same quantity under the "
        "same limits (`docs/formulation.md`), so our F2 column is not comparable with the paper's; only F1 "
        "and the dimensionless indicators are.",
        "* **N_eval in Table IX is not a whole number of generations.** Generational NSGA-II and HMODE with "
        "a population of 100 evaluate 100 individuals per generation, yet the table gives 105–161 evaluations "
        "in 2 s, barely more than the initial population. Either the paper counts differently or its 2 s "
        "ended inside the second generation; at its 0.012–0.019 s per evaluation, 100 evaluations alone take "
        "1.2–1.9 s, so its T_run = 2 s can hardly exceed a T_1stgen that includes the first offspring "
        "generation. Our evaluation is vectorised and orders of magnitude faster, so our N_eval and AE are "
        "not comparable with the paper's in absolute terms; only the ranking of the two algorithms is.",
        "* **Table X's 'optimal travel time' is the compromise's F1** (22.4 and 21.2 for app1 are Table IV's "
        "NSGA-II and HMODE rows, 24.4 and 22.6 for app5 Table VIII's), not the front's minimum F1; Table I's "
        "best cell (22.4) and Table II's CR = 0.95 (21.2) are the same numbers. We give both.",
        "* **app1 does not reach the paper's F_min** with our calibrated scene: with the paper's robot "
        "(angular acceleration <= 1/39 rad/s^2) the detour around obstacle 1 needs >= 14.5 s of turning alone "
        "and the paper's budget finds about 1.5–1.6 times its 20.7 s (`docs/calibration.md`; Table X above has this reproduction's values). Apps 2–5 were "
        "calibrated so that NSGA-II's min F1 is within ±25 % of the paper's F_min; that calibration used "
        "NSGA-II only, which may favour it.",
    ]


def run_facts(s: Settings, command: str, walls: dict, git: str) -> list:
    """The report's header bullets: command, date, wall times, machine, budget."""
    param = f", parameter study {walls['param_study']:.0f} s" if s.param_study else ""
    return [f"* Command: `{command}`",
            f"* Date: {datetime.datetime.now().astimezone().isoformat(timespec='minutes')}; wall time "
            f"{walls['total']:.0f} s in all (main and effort runs {walls['main_and_effort']:.0f} s{param}; "
            f"the rest is analysis and figures) on {s.workers} worker process(es); machine: {platform.platform()}, "
            f"Python {platform.python_version()}, pymoo {_pymoo_version()}; code {git}.",
            f"* Budget: pop {s.pop_size}, {s.n_gen} generations, seeds 1–{s.seeds}, both paper presets "
            "(`make_preset('nsga2' | 'hmode')`, corridor initial sampling); effort runs with "
            f"`(\"time\", {s.t_run})`.",
            "* Timings were taken with the worker processes running side by side (one per core), so OO and AE "
            "include that load; they are comparable between the two algorithms, which ran interleaved. "
            f"Load average (1 min) at the end: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (other "
            "processes on the machine also perturb the timings; see the T_1stgen column below)."]


def _pymoo_version() -> str:
    import pymoo
    return pymoo.__version__


def git_version() -> str:
    """``git describe --always --dirty`` of the package's repository, or 'unknown'."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=10)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def default_command(s: Settings, out_dir, report_path) -> str:
    """The ``wmr-plan reproduce`` command line equivalent to the settings (budget options excluded)."""
    cmd = f"wmr-plan reproduce --apps {','.join(s.apps)} --seeds {s.seeds} --workers {s.workers} --out {out_dir}"
    cmd += f" --report {report_path}" if report_path else ""
    cmd += " --param-study" if s.param_study else ""
    if (s.pop_size, s.n_gen, s.t_run) != (Settings.pop_size, Settings.n_gen, Settings.t_run):
        cmd += f"  [internal: pop_size={s.pop_size}, n_gen={s.n_gen}, t_run={s.t_run}]"
    return cmd


def _method_section(s: Settings, analyses: list) -> list:
    lines = ["## How the numbers are obtained", "",
             "* Each cell is **our median over the seeds, with (min–max)**, next to the paper's value.",
             "* **Front** of a run: the feasible members of pymoo's `res.opt`. **F_min, F_max** (Tables IV–VIII): "
             "`union_bounds` of the NSGA-II and HMODE fronts of the *same seed* (the paper prints one shared row); "
             "each algorithm's compromise is the AFMF (eq. 23) maximum of its front under those bounds.",
             "* **RNI** (eq. 24): feasible non-dominated members of the final population `res.pop` / pop size.",
             "* **SSM** (eq. 25, raw objective values as in the paper): `ssm(front, extremes)` with the extremes "
             "taken from the **reference front = non-dominated union of all runs of both algorithms on that "
             "application** (its min-F1 and its min-F2 end points). Lower is better.",
             "* **OO** (eq. 26): T_total = wall time of `minimize` in the main run, T_PFP = time inside the problem's "
             "`_evaluate` measured by `TimedProblem`.",
             f"* **AE** (eq. 27): a separate run per (app, algorithm, seed) with pymoo's `(\"time\", {s.t_run})` "
             "termination; AE = T_run / N_eval, N_eval = the evaluator's count when pymoo stopped. T_1stgen = time "
             "from the call of `minimize` to the end of the first offspring generation (pymoo iteration 2, which "
             "includes the initial population); T_run > T_1stgen is checked per run (table below).",
             "* **HV and IGD+** (not in the paper): fixed normalisation per application from "
             "`wmr_pymoo/indicators/reference.py`; HV reference point 1.1 in normalised coordinates; IGD+ against the "
             "reference front above. " + SOURCE, "",
             "| app | ideal (F1, F2) | nadir (F1, F2) | reference front size |", "|---|---|---|---|"]
    for a in analyses:
        n = a["normalization"]
        lines.append(f"| {a['app']} | ({n['ideal'][0]:g}, {n['ideal'][1]:g}) | ({n['nadir'][0]:g}, "
                     f"{n['nadir'][1]:g}) | {len(a['reference_front'])} |")
    return lines + [""]


def _figure_section(analyses: list, figures: dict, rel) -> list:
    lines = ["## Figures 7–11: compromise paths", "",
             "Each application's scene with both algorithms' compromise paths, from each algorithm's median-HV "
             "seed; moving obstacles (and app5's goal) drawn at five times from 0 to the longer T, with the "
             "robot's positions at those times as dots.", ""]
    for a in analyses:
        f = figures[a["app"]]
        lines += [f"![Fig. {FIG_PATHS[a['app']]}, {a['app']}]({rel(f['paths'])})", ""]
    lines += ["## Figures 12–16: fronts", "",
              "Feasible fronts of every seed (thin) with the median-HV seed's front bold and its compromise "
              "starred.", ""]
    for a in analyses:
        f = figures[a["app"]]
        lines += [f"![Fig. {FIG_FRONTS[a['app']]}, {a['app']}]({rel(f['fronts'])})", ""]
    return lines


def _param_section(s: Settings, cells: dict, command: str) -> list:
    if not s.param_study:
        return ["## Tables I and II (parameter study)", "",
                "Not run for this report (add `--param-study`).", ""]
    return (["## Table I: NSGA-II, crossover × mutation probability, min F1 on app1 (s)", "",
             f"Median over seeds 1–{s.param_seeds} (fewer seeds than the main tables) of each run's minimum F1; "
             "cell = ours / paper. Same budget and operators as the preset otherwise.", ""]
            + table_i(cells)
            + ["## Table II: HMODE, crossover constant CR, F1 on app1 (s)", "",
               f"Seeds 1–{s.param_seeds}.", ""] + table_ii(cells))


def build_report(s: Settings, analyses: list, cells: dict, figures: dict, report_path: Path, command: str,
                 walls: dict) -> str:
    """The whole REPORT.md text."""
    rel = lambda p: Path(p).resolve().relative_to(report_path.parent.resolve()).as_posix()  # noqa: E731
    lines = ["# Reproduction of Jeyaraj et al.'s Tables I–X and Figures 7–16 with wmr_pymoo", "",
             "Generated by `wmr_pymoo.experiments.reproduction` (`wmr-plan reproduce`); every number here is computed from the "
             "runs of this command, which also writes them all at full precision to `results.json` in its "
             "output folder.", ""]
    lines += run_facts(s, command, walls, git_version()) + [""] + _method_section(s, analyses)
    lines += ["## Tables IV–VIII: extreme values and best compromise", "",
              "F2 is **not comparable** with the paper's (see the discussion); F1 and mu_avg are.", ""]
    for a in analyses:
        lines += table_afmf(a)
    lines += ["## Table IX: performance metrics", "", "HV, IGD+ and the front size are additions.", ""]
    lines += table_ix(analyses) + ["Measured times behind OO and AE:", ""] + table_timing(analyses)
    lines += ["## Table X: travel time against Patle et al.", "",
              "Patle et al.'s and the paper's numbers are quoted from the paper's Table X. Ours: the compromise's "
              "F1 (median (min–max) over seeds, as in Tables IV and VIII) and the lowest F1 on any seed's front.", ""] + table_x(analyses)
    lines += _param_section(s, cells, command) + _figure_section(analyses, figures, rel)
    lines += ["## Discussion", "",
              "Verdicts are mechanical: *supported* if HMODE's median is better in every application where both "
              "medians exist, *not supported* if in none, *mixed* otherwise; ties count as not better. With "
              f"{s.seeds} seed(s) per cell, differences of a few percent are within the seed-to-seed spread "
              "shown as (min–max) above.", ""] + discussion(analyses)
    return "\n".join(lines) + "\n"
