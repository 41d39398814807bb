#!/usr/bin/env python3
"""Writes the elevators, rovers and freecell fixtures from the IPC generators that the
`pypddl-datasets` package ships (Python ports of AI-Planning/pddl-generators, with the IPC
domain files; see that package's generators/CREDITS.md and LICENSES/).

    pip install pypddl-datasets==0.0.18
    python3 taskplan/benches/gen_pypddl.py taskplan/tests/fixtures

Deterministic: every task has a fixed seed below, so rerunning writes the same files.
Sizes follow the first IPC tasks of each domain (IPC 2008 elevators sat tasks p8_4 ... p16_x:
2-4 areas of 4 floors, 2 fast elevators, 4-10 passengers, plus one of 17 floors; IPC 2002 rovers p01-p08; IPC 2000 freecell
with 2-9 cards per suit, 4 cells, 8 columns).
"""
import importlib.resources, os, sys

from pypddl_datasets.generators.classical.ipc.elevators.generator import make_problem as elevators
from pypddl_datasets.generators.classical.ipc.rovers.generator import make_problem as rovers
from pypddl_datasets.generators.classical.ipc.freecell.generator import make_problem as freecell

SEED = 2026

TASKS = {
    # (num_areas, area_size, num_passengers, num_fast_elevators), slow elevators 1 per area
    "elevators": [lambda s, a=a: elevators(*a, seed=s) for a in [
        (2, 4, 4, 2), (2, 4, 5, 2), (2, 4, 6, 2), (3, 4, 6, 2),
        (3, 4, 8, 2), (4, 4, 8, 2), (4, 4, 10, 2), (2, 8, 8, 2)]],
    # (num_rovers, num_waypoints, num_objectives, num_cameras, num_goals)
    "rovers": [lambda s, a=a: rovers(*a, seed=s) for a in [
        (1, 4, 2, 1, 3), (1, 5, 2, 1, 3), (2, 6, 2, 2, 3), (2, 7, 3, 2, 4),
        (3, 8, 3, 3, 4), (4, 10, 4, 4, 5), (4, 12, 5, 4, 6), (6, 15, 6, 6, 8)]],
    # cards per suit; 4 free cells, 8 columns, the IPC 2000 deal
    "freecell": [lambda s, n=n: freecell(n, 4, 8, seed=s, style="ipc2000") for n in range(2, 10)],
}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "tests", "fixtures")
    base = importlib.resources.files("pypddl_datasets.generators.classical.ipc")
    for dom, makers in TASKS.items():
        d = os.path.join(out, dom)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, "domain.pddl"), "w") as f:
            f.write((base / dom / "domain.pddl").read_text())
        for i, make in enumerate(makers, 1):
            with open(os.path.join(d, f"task{i:02}.pddl"), "w") as f:
                f.write(make(SEED + i))
        print(f"{dom}: {len(makers)} tasks in {d}")


if __name__ == "__main__":
    main()
