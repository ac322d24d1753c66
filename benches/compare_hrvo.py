"""HRVO 2D: iavoid against the HRVO paper's authors' library (snape/HRVO), decision by decision.

Builds snape/HRVO (default commit 1a13e4d, the last before its relative position
was reversed) in double precision with the one-step harness
``benches/hrvo_reference/harness.cc``, in four variants: the library as it is,
and with each of iavoid's two deliberate deviations applied to it (and both):

* ``side``: the HRVO side from the current velocities, det(p_j − p_i, v_i − v_j) > 0,
  as Snape et al. 2011 define it; the library uses both agents' *preferred*
  velocities, which an agent sensing its neighbours cannot observe;
* ``sign``: the second branch's apex with the geometric sign, on the RVO's edge
  (the library's ``0.5 det(v_i − v_j, side1)/d`` has the opposite sign and puts
  the apex off the RVO edge; ``crates/avoid/src/vo/apex.rs`` tests that ours lies
  on both edges).

Random scenes: 2–24 agents, radius 0.5, preferred speed 1.5 in a random
direction (the library's goal placed along it), top speed 2, non-overlapping
positions, infinite acceleration and neighbour range; velocities either equal to
the preferred ones (``pref``) or uniform in the speed disc (``random``). Every
agent's decision of one step, all preferred velocities computed first.

A decision *agrees* when ‖v_iavoid − v_library‖ < 1e-3 m/s. Each disagreement is
attributed to the first variant that agrees with ours (side, sign, both); the
rest are classified as ``fallback`` (no candidate is free: ours takes the
least-penetrating one, the library the candidate whose first violated cone has
the largest index), ``ours nearer`` (ours is free and nearer the preferred
velocity: our candidate set is complete, the library's lacks e.g. apexes and the
preferred direction on the speed circle) or ``unexplained``. Prints one table
per velocity mode and ``agreement_after_deviations X`` per mode.

Like for like: iavoid's HRVO with the library's behaviour (``hrvo_variant="snape"``,
``fallback="snape"``) against the library as it is; prints
``agreement_snape_variant[mode] X`` (100.00 for both modes at 1a13e4d).

Usage: python benches/compare_hrvo.py [--src PATH_TO_HRVO_GIT] [--commit 1a13e4d]
       [--scenes 500] [--seed 0] [--build DIR]

``--src`` defaults to cloning https://github.com/snape/HRVO into the build
directory; a C++11 compiler (``c++``/``g++``) is required.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np

HERE = Path(__file__).resolve().parent
HARNESS = HERE / "hrvo_reference" / "harness.cc"
RADIUS, PREF_SPEED, MAX_SPEED, DT, TOL = 0.5, 1.5, 2.0, 0.25, 1e-3
VARIANTS: Dict[str, Tuple[str, ...]] = {
    "library": (),
    "side": ("side",),
    "sign": ("sign",),
    "side+sign": ("side", "sign"),
}


def to_double(text: str) -> str:
    """The library's source with every float a double (and float literals unsuffixed)."""
    text = re.sub(r"\bfloat\b", "double", text)
    return re.sub(r"(\d+\.\d*(?:[eE][-+]?\d+)?)F\b", r"\1", text)


def patch(text: str, which: str) -> str:
    """Apply one deviation to ``Agent.cc`` (each pattern must occur exactly once)."""
    if which == "side":
        pattern = r"prefVelocity_\s*-\s*other->prefVelocity_"
        new = "velocity_ - other->velocity_"
    elif which == "sign":
        pattern = (
            r"0\.5\s*\*\s*(det\(\s*(?:velocity_\s*-\s*other->velocity_|relativeVelocity),"
            r"\s*velocityObstacle\.side1_\))"
        )
        new = r"-0.5 * \1"
    else:
        raise ValueError(which)
    out, n = re.subn(pattern, new, text)
    if n != 1:
        raise SystemExit(f"patch {which!r}: {n} matches in Agent.cc (expected 1)")
    return out


def checkout(src: str, commit: str, build: Path) -> Path:
    """The library's ``src/`` directory at ``commit``, exported from a git repository."""
    repo = Path(src) if src else build / "HRVO.git"
    if not src and not repo.exists():
        subprocess.run(
            ["git", "clone", "--bare", "https://github.com/snape/HRVO", str(repo)], check=True
        )
    out = build / f"src-{commit}"
    if not out.exists():
        tmp = build / "export.tar"
        git_dir = repo if (repo / "HEAD").exists() else repo / ".git"
        subprocess.run(
            ["git", f"--git-dir={git_dir}", "archive", "-o", str(tmp), commit, "src"], check=True
        )
        out.mkdir(parents=True)
        subprocess.run(["tar", "-xf", str(tmp), "-C", str(out)], check=True)
        tmp.unlink()
    return out / "src"


def build_variant(src: Path, name: str, patches: Tuple[str, ...], build: Path) -> Path:
    """Compile the harness against the double-precision library with ``patches``."""
    d = build / f"variant-{name}"
    exe = d / "harness"
    if exe.exists():
        return exe
    d.mkdir(parents=True, exist_ok=True)
    for f in list(src.glob("*.cc")) + list(src.glob("*.h")):
        text = to_double(f.read_text())
        if f.name == "Agent.cc":
            for p in patches:
                text = patch(text, p)
        (d / f.name).write_text(text)
    (d / "Export.h").write_text("#ifndef HRVO_EXPORT\n#define HRVO_EXPORT\n#endif\n")
    shutil.copy(HARNESS, d / "harness.cc")
    cxx = shutil.which("c++") or shutil.which("g++") or "c++"
    sources = [str(p) for p in sorted(d.glob("*.cc")) if p.name != "Export.cc"]
    subprocess.run(
        [
            cxx,
            "-O2",
            "-std=c++11",
            "-DHRVO_DIFFERENTIAL_DRIVE=0",
            "-I",
            str(d),
            *sources,
            "-o",
            str(exe),
        ],
        check=True,
    )
    return exe


def scenes(count: int, seed: int, mode: str) -> List[Tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Random non-overlapping scenes: (positions, velocities, preferred velocities)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        n = int(rng.integers(2, 25))
        side = 2.0 + 2.0 * np.sqrt(n)
        pos: List[np.ndarray] = []
        while len(pos) < n:
            p = rng.uniform(-side / 2, side / 2, 2)
            if all(np.linalg.norm(p - q) > 2 * RADIUS + 1e-3 for q in pos):
                pos.append(p)
        ang = rng.uniform(0.0, 2 * np.pi, n)
        pref = PREF_SPEED * np.stack([np.cos(ang), np.sin(ang)], axis=1)
        if mode == "pref":
            vel = pref.copy()
        else:
            a = rng.uniform(0.0, 2 * np.pi, n)
            s = MAX_SPEED * np.sqrt(rng.uniform(0.0, 1.0, n))
            vel = np.stack([s * np.cos(a), s * np.sin(a)], axis=1)
        out.append((np.array(pos), vel, pref))
    return out


def library(exe: Path, batch: List[Tuple[np.ndarray, np.ndarray, np.ndarray]]) -> List[np.ndarray]:
    """Per scene, the library's new velocities and whether each is free: (n, 3)."""
    lines = [str(len(batch))]
    for p, v, g in batch:
        lines.append(f"{len(p)} {DT!r}")
        for row in np.concatenate([p, v, g], axis=1).tolist():
            lines.append(" ".join(repr(x) for x in row) + f" {RADIUS!r} {MAX_SPEED!r}")
    res = subprocess.run(
        [str(exe)], input="\n".join(lines) + "\n", capture_output=True, text=True, check=True
    )
    values = np.array(res.stdout.split(), dtype=np.float64).reshape(-1, 3)
    out, k = [], 0
    for p, _, _ in batch:
        out.append(values[k : k + len(p)])
        k += len(p)
    return out


#: Our parameters for the library's behaviour (``hrvo_variant`` and ``fallback``).
SNAPE = {"hrvo_variant": "snape", "fallback": "snape"}


def ours(
    batch: List[Tuple[np.ndarray, np.ndarray, np.ndarray]], params: Dict[str, str] | None = None
) -> List[Tuple[np.ndarray, Any]]:
    """Per scene, our HRVO's new velocities and which decisions found no free candidate."""
    from iavoid import _native

    out = []
    for p, v, g in batch:
        vel, info = _native.avoid_world(
            "hrvo",
            p,
            v,
            g,
            RADIUS,
            MAX_SPEED,
            1e9,
            len(p),
            DT,
            None,
            None,
            None,
            dict(params or {}),
            with_info=True,
        )
        out.append((vel, info["region_empty"]))
    return out


#: Outcome classes of one decision, in table order.
CLASSES = ("agree", "side", "sign", "side+sign", "fallback", "ours nearer", "unexplained")


def classify(v: np.ndarray, free: bool, pref: np.ndarray, lib: Dict[str, np.ndarray]) -> str:
    """The class of our decision ``v`` (``free``: a free candidate existed) given each
    library variant's row (vx, vy, free) for the same agent."""
    for name, label in (("library", "agree"), ("side", "side"), ("sign", "sign")):
        if np.linalg.norm(v - lib[name][:2]) < TOL:
            return label
    both = lib["side+sign"]
    if np.linalg.norm(v - both[:2]) < TOL:
        return "side+sign"
    if not free and both[2] == 0.0:
        return "fallback"
    if free and np.linalg.norm(v - pref) < np.linalg.norm(both[:2] - pref):
        return "ours nearer"
    return "unexplained"


def compare(
    batch: List[Tuple[np.ndarray, np.ndarray, np.ndarray]],
    exes: Dict[str, Path],
) -> Dict[str, int]:
    """Counts of :data:`CLASSES` over every agent's decision in ``batch``."""
    libs = {name: library(exe, batch) for name, exe in exes.items()}
    counts = dict.fromkeys(CLASSES, 0)
    for s, ((p, _, g), (v, empty)) in enumerate(zip(batch, ours(batch))):
        for i in range(len(p)):
            row = {name: out[s][i] for name, out in libs.items()}
            counts[classify(v[i], not bool(empty[i]), g[i], row)] += 1
    return counts


def like_for_like(
    batch: List[Tuple[np.ndarray, np.ndarray, np.ndarray]], exe: Path
) -> Tuple[int, int]:
    """(agreeing, total) decisions of our ``hrvo_variant="snape", fallback="snape"``
    against the library as it is (``exe``)."""
    lib = library(exe, batch)
    agree = total = 0
    for (p, _, _), (v, _), row in zip(batch, ours(batch, SNAPE), lib):
        agree += int((np.linalg.norm(v - row[:, :2], axis=1) < TOL).sum())
        total += len(p)
    return agree, total


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", default="", help="a git repository of snape/HRVO (default: clone)")
    ap.add_argument("--commit", default="1a13e4d")
    ap.add_argument("--scenes", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--build", default="", help="build directory (default: a temporary one)")
    args = ap.parse_args()
    build = Path(args.build) if args.build else Path(tempfile.mkdtemp(prefix="hrvo-ref-"))
    build.mkdir(parents=True, exist_ok=True)
    src = checkout(args.src, args.commit, build)
    tag = args.commit
    exes = {n: build_variant(src, f"{tag}-{n}", p, build) for n, p in VARIANTS.items()}
    print(f"snape/HRVO at {args.commit} (double), {args.scenes} scenes per mode, seed {args.seed}")
    names = ("Agree", "Side rule", "Apex sign", "Both", "Fallback", "Ours nearer", "Unexplained")
    header = "| Velocities | Decisions | " + " | ".join(names) + " |"
    print(header)
    print("|" + "---|" * (len(names) + 2))
    summary = []
    for mode in ("pref", "random"):
        c = compare(scenes(args.scenes, args.seed, mode), exes)
        total = sum(c.values())
        cells = " | ".join(f"{100.0 * c[k] / total:.2f} %" for k in CLASSES)
        label = "velocity = preferred" if mode == "pref" else "random"
        print(f"| {label} | {total} | {cells} |")
        after = c["agree"] + c["side"] + c["sign"] + c["side+sign"]
        summary.append(f"agreement_raw[{mode}] {100.0 * c['agree'] / total:.2f}")
        summary.append(f"agreement_after_deviations[{mode}] {100.0 * after / total:.2f}")
        summary.append(f"unexplained[{mode}] {c['unexplained']}")
    print("\n".join(summary))
    print()
    print('Like for like: hrvo_variant="snape", fallback="snape" against the library as it is')
    for mode in ("pref", "random"):
        agree, total = like_for_like(scenes(args.scenes, args.seed, mode), exes["library"])
        print(f"agreement_snape_variant[{mode}] {100.0 * agree / total:.2f} ({agree}/{total})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
