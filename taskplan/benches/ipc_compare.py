#!/usr/bin/env python3
"""Side-by-side benchmark of taskplan, pyperplan and Fast Downward on tests/fixtures.

Each planner runs as a whole process (parsing/translation included) with a time limit per
problem; the script prints a Markdown table: solved, wall time, plan length, expansions.

    cargo build -p taskplan --release --example pddl
    pip install pyperplan up-fast-downward
    python3 taskplan/benches/ipc_compare.py [--limit 30] [--domains blocksworld,gripper,...] [--json out.jsonl]

After the table it prints a summary: solved and total wall time per planner (timeouts count
with the limit), taskplan's speedup over pyperplan on the problems both solve, and taskplan's
total wall time as a fraction of Fast Downward's (over the whole set, and over the problems
both solve).

Configurations compared (all greedy with the FF heuristic):
  taskplan  : --search lazy-gbfs --heuristic hff   (Fast Downward's lazy greedy FF, boosted preferred ops)
  taskplan-plus1: --search lazy-gbfs --heuristic hff-plus1 (the same with every cost + 1, as LAMA)
  taskplan-ehc: --search ehc --heuristic hff       (FF's enforced hill-climbing + GBFS fallback)
  pyperplan : -s gbf -H hff                        (greedy best-first with h_FF)
  fd        : --evaluator h=ff() --search lazy_greedy([h],preferred=[h])
Every taskplan plan is also checked by taskplan's lifted validator (--validate).
"""
import argparse, glob, json, os, re, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
FIX = os.path.join(HERE, "..", "tests", "fixtures")
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(HERE, "..", "..", "target"))
OURS = os.path.join(TARGET, "release", "examples", "pddl")


def fd_script():
    try:
        import importlib.util
        spec = importlib.util.find_spec("up_fast_downward")
        if spec and spec.submodule_search_locations:
            p = os.path.join(list(spec.submodule_search_locations)[0], "downward", "fast-downward.py")
            if os.path.exists(p):
                return p
    except Exception:
        pass
    return None


def run(cmd, limit, cwd):
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=limit, cwd=cwd)
        dt = time.perf_counter() - t0
        return p.returncode, p.stdout + p.stderr, dt
    except subprocess.TimeoutExpired:
        return None, "", limit


def ours(search, heuristic="hff"):
    def go(dom, prob, limit, tmp):
        rc, out, dt = run([OURS, dom, prob, "--search", search, "--heuristic", heuristic, "--validate", "--time-limit", str(limit)], limit + 5, tmp)
        m = re.search(r"; cost = (\d+)", out)
        e = re.search(r"expanded (\d+)", out)
        ok = rc == 0 and m and "plan valid" in out
        length = sum(1 for line in out.splitlines() if line.startswith("("))
        return ok, dt, length if m else None, int(e.group(1)) if e else None
    return go


def pyperplan(dom, prob, limit, tmp):
    rc, out, dt = run(["pyperplan", "-s", "gbf", "-H", "hff", dom, prob], limit, tmp)
    m = re.search(r"Plan length: (\d+)", out)
    e = re.search(r"(\d+) Nodes expanded", out)
    sol = prob + ".soln"
    if os.path.exists(sol):
        os.remove(sol)
    return rc == 0 and m is not None, dt, int(m.group(1)) if m else None, int(e.group(1)) if e else None


def fast_downward(dom, prob, limit, tmp):
    fd = fd_script()
    if fd is None:
        return None, 0, None, None
    rc, out, dt = run([sys.executable, fd, "--plan-file", os.path.join(tmp, "fd.plan"), dom, prob, "--evaluator", "h=ff()", "--search", "lazy_greedy([h],preferred=[h])"], limit, tmp)
    m = re.search(r"Plan length: (\d+)", out)
    e = re.search(r"Expanded (\d+) state", out)
    return rc == 0 and m is not None, dt, int(m.group(1)) if m else None, int(e.group(1)) if e else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--limit", type=float, default=30.0)
    ap.add_argument("--domains", default="blocksworld,gripper,logistics,miconic,satellite,visitall,depots,elevators,rovers,freecell,grocery")
    ap.add_argument("--json", help="also write one JSON line per (problem, planner) to this file")
    a = ap.parse_args()
    rows = []
    planners = [("taskplan", ours("lazy-gbfs")), ("taskplan-plus1", ours("lazy-gbfs", "hff-plus1")), ("taskplan-ehc", ours("ehc")), ("pyperplan", pyperplan), ("fd", fast_downward)]
    tmp = os.path.join("/tmp", "taskplan-bench")
    os.makedirs(tmp, exist_ok=True)
    totals = {n: [0, 0.0] for n, _ in planners}
    print("| problem | " + " | ".join(f"{n} time s / len / exp" for n, _ in planners) + " |")
    print("|---|" + "---|" * len(planners))
    for d in a.domains.split(","):
        dom = os.path.join(FIX, d, "domain.pddl")
        probs = sorted(glob.glob(os.path.join(FIX, d, "task*.pddl")))
        if d == "grocery":
            probs = [os.path.join(FIX, d, "problem-grocery-2.pddl")]
        for prob in probs:
            row = []
            for n, f in planners:
                ok, dt, length, exp = f(os.path.abspath(dom), os.path.abspath(prob), a.limit, tmp)
                rows.append({"problem": f"{d}/{os.path.basename(prob)}", "planner": n, "solved": bool(ok), "wall_s": dt, "length": length, "expanded": exp})
                if ok is None:
                    row.append("n/a")
                    continue
                totals[n][1] += dt
                if ok:
                    totals[n][0] += 1
                    row.append(f"{dt:.2f} / {length} / {exp}")
                else:
                    row.append(f"unsolved ({dt:.1f})")
            print(f"| {d}/{os.path.basename(prob)} | " + " | ".join(row) + " |", flush=True)
    print("| **total solved / wall s** | " + " | ".join(f"**{totals[n][0]} / {totals[n][1]:.1f}**" for n, _ in planners) + " |")
    if a.json:
        with open(a.json, "w") as f:
            for r in rows:
                f.write(json.dumps(r) + "\n")
    summary(rows, [n for n, _ in planners])


def summary(rows, names):
    """Totals, speedup over pyperplan and ratio to Fast Downward, computed from the rows."""
    by = {}
    for r in rows:
        by.setdefault(r["planner"], {})[r["problem"]] = r
    print()
    print(f"{len(by.get(names[0], {}))} problems")
    for n in names:
        rs = by.get(n, {}).values()
        print(f"- {n}: solved {sum(r['solved'] for r in rs)}, total wall {sum(r['wall_s'] for r in rs):.1f} s")

    def both(x, y):
        return [p for p in by.get(x, {}) if by[x][p]["solved"] and by.get(y, {}).get(p, {}).get("solved")]

    for ours in [n for n in names if n.startswith("taskplan")]:
        for other in ["pyperplan", "fd"]:
            if other not in by:
                continue
            common = both(ours, other)
            t_o = sum(by[ours][p]["wall_s"] for p in common)
            t_x = sum(by[other][p]["wall_s"] for p in common)
            all_o = sum(r["wall_s"] for r in by[ours].values())
            all_x = sum(r["wall_s"] for r in by[other].values())
            print(f"- {ours} vs {other}: both solve {len(common)}; there {t_o:.2f} s vs {t_x:.2f} s "
                  f"(speedup {t_x / max(t_o, 1e-9):.1f}x); whole set {all_o:.1f} s vs {all_x:.1f} s "
                  f"(ratio {all_o / max(all_x, 1e-9):.2f})")


if __name__ == "__main__":
    main()
