#!/usr/bin/env python3
"""Robustness probe (not part of CI): mutate every scalar of the example
designs and every numeric flag of valid invocations, run the command, and
report what a user must never see: a panic (exit 101), death by a signal,
or a NaN in a written table of a run that exited 0.

Each design field in turn takes 0, -1, 1e-300, 1e300, nan, inf, -inf, 2**62
and 0.5 (strings: "", "bogus", "ü"); each numeric flag takes the same, and
range flags (A:B:COUNT) malformed or degenerate ranges. A refusal (exit 2)
is the expected answer; its message is logged for reading. Timeouts are
logged but are not findings (a huge iteration count is the user's choice).

Usage: scripts/mutate-inputs.py [--bin target/release/aperture] [--log FILE]
                                [--only designs|flags] [--example NAME.toml] [--timeout S]
Session 14 ran about 2,800 cases this way (about 40 minutes on 2 cores);
every finding then is fixed and has its own test.
"""
import argparse
import json
import math
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib

REPO = pathlib.Path(__file__).resolve().parent.parent
EX = REPO / "examples"
SCENE = str(REPO / "data/images/camera.png")

# example, command (with {d} the mutated design, {o} an output folder),
# overrides that keep the runs short
DESIGN_CASES = [
    ("clear_f2.toml", ["psf", "{d}", "--out", "{o}"], {}),
    ("cubic_f2.toml", ["through-focus", "{d}", "--w20", "-1:1:5", "--out", "{o}"], {}),
    ("log_asphere_f2.toml", ["psf", "{d}", "--out", "{o}"], {}),
    ("cooke_triplet.toml", ["lens", "{d}", "--out", "{o}"], {}),
    ("cooke_triplet.toml", ["lens-scale", "{d}", "--scales", "1,2", "--f-numbers", "4,8"], {}),
    ("singlet_lac9.toml", ["psf", "{d}", "--out", "{o}"], {}),
    ("tombo.toml", ["multiaperture", "analyze", "{d}", "--out", "{o}"], {}),
    ("tombo.toml", ["multiaperture", "simulate", "{d}", "--scene", SCENE, "--out", "{o}"], {}),
    ("cassi.toml", ["cassi", "simulate", "{d}", "--chart", "--out", "{o}"],
     {("cassi", "rows"): 32, ("cassi", "columns"): 32}),
    ("edof.toml", ["edof", "{d}", "--out", "{o}"],
     {("edof", "scene_size"): 64, ("edof", "optimise_steps"): 2,
      ("edof", "regimes_full_well_e"): [1000], ("edof", "regimes_read_noise_e"): [3],
      ("edof", "distances"): 3, ("sampling", "pupil_samples"): 64}),
]

FLAG_CASES = [
    ["dof", "--focal-length-mm", "50", "--f-number", "2", "--coc-um", "5", "--focus-m", "3"],
    ["through-focus", str(EX / "clear_f2.toml"), "--w20", "-1:1:5", "--out", "{o}"],
    ["psf", str(EX / "cooke_triplet.toml"), "--field-deg", "14", "--opd-samples", "96", "--out", "{o}"],
    ["lens", str(EX / "cooke_triplet.toml"), "--rays", "16", "--opd-samples", "64", "--out", "{o}"],
    ["lens-scale", str(EX / "singlet_lac9.toml"), "--scales", "1,2", "--f-numbers", "4,8", "--rays", "16"],
    ["tomography", "radon", SCENE, "--angles-deg", "0:180:30", "--out", "{o}"],
    ["superres", "{sim}", "--scale", "4", "--cutoff", "1.5", "--fill-factor", "1", "--sigma", "0.01",
     "--lambda", "0.01", "--iterations", "5", "--out", "{o}"],
    ["lightfield", "refocus", "{sim}", "--design", str(EX / "tombo.toml"), "--depths-m", "2:5:3", "--out", "{o}"],
    ["lightfield", "depth", "{sim}", "--design", str(EX / "tombo.toml"), "--near-m", "2", "--far-m", "5",
     "--window-px", "5", "--min-confidence", "0.1", "--out", "{o}"],
]

NUMBERS = [0, -1, 1e-300, 1e300, float("nan"), float("inf"), float("-inf"), 2**62, 0.5]
STRINGS = ["", "bogus", "ü"]
FLAG_NUMBERS = ["0", "-1", "nan", "inf", "-inf", "1e300", "1e-300", "0.5", "99999999999", ""]
FLAG_RANGES = ["1:1:0", "2:1:3", "nan:1:3", "0:inf:3", "0:1:1", "0:1:100000000", "a:b:c", "1:2", "-5:-1:3"]
FLAG_LISTS = ["", "0", "-1,2", "nan", "inf,1", "1e300", "1,1,1"]
# tables that may legitimately say "inf" (a far limit at infinity, an unknown depth)
NAN = re.compile(r"(?i)(^|[,\s:\[])(nan|-?inf(inity)?)([,\s\]]|$)")


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def is_table_list(v):
    return isinstance(v, list) and v and isinstance(v[0], dict)


def dump(doc, prefix=()):
    """A TOML writer enough for the examples: tables, arrays of tables, values."""
    out = [f"{k} = {toml_value(v)}" for k, v in doc.items()
           if not isinstance(v, dict) and not is_table_list(v)]
    for k, v in doc.items():
        name = ".".join(prefix + (k,))
        if isinstance(v, dict):
            out += [f"\n[{name}]", dump(v, prefix + (k,))]
        elif is_table_list(v):
            for item in v:
                out += [f"\n[[{name}]]", dump(item, prefix + (k,))]
    return "\n".join(out)


def leaves(doc, path=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from leaves(v, path + (k,))
    elif is_table_list(doc):
        for i, v in enumerate(doc):
            yield from leaves(v, path + (i,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield path + (i,), v
    else:
        yield path, doc


def set_path(doc, path, value):
    for p in path[:-1]:
        doc = doc[p]
    doc[path[-1]] = value


class Runner:
    def __init__(self, binary, log, timeout):
        self.binary, self.log, self.timeout = binary, log, timeout
        self.findings = 0

    def run(self, args, tag, design_text=None):
        tmp = pathlib.Path(tempfile.mkdtemp(prefix="mutate"))
        d, o = tmp / "design.toml", tmp / "out"
        if design_text is not None:
            d.write_text(design_text)
        argv = [str(self.binary), "--quiet", "--max-memory-gb", "2"]
        argv += [a.replace("{d}", str(d)).replace("{o}", str(o)) for a in args]
        try:
            p = subprocess.run(argv, capture_output=True, text=True, timeout=self.timeout, cwd=EX)
            rc, err = p.returncode, p.stderr
        except subprocess.TimeoutExpired:
            rc, err = "timeout", ""
        bad = ""
        if rc == 101 or (isinstance(rc, int) and rc < 0):
            bad = "PANIC/SIGNAL"
        elif rc == 0 and o.is_dir():
            for f in o.rglob("*.csv"):
                if f.stat().st_size < 5_000_000 and NAN.search(f.read_text(errors="ignore")):
                    bad = f"NaN/inf in {f.name}"
                    break
        last = err.strip().splitlines()[-1][:300] if err.strip() else ""
        self.log.write(f"{tag}\trc={rc}\t{bad}\t{last}\n")
        self.log.flush()
        if bad:
            self.findings += 1
            print(f"{bad}: {tag}: {last}", flush=True)
            if design_text is not None:
                keep = pathlib.Path(self.log.name).with_suffix(f".{self.findings}.toml")
                keep.write_text(design_text)
        shutil.rmtree(tmp, ignore_errors=True)


def designs(r, only=None):
    for name, argv, overrides in DESIGN_CASES:
        if only and name != only:
            continue
        base = tomllib.loads((EX / name).read_text())
        if "scene" in base.get("edof", {}):
            base["edof"]["scene"] = str((EX / base["edof"]["scene"]).resolve())
        for p, v in overrides.items():
            set_path(base, p, v)
        for path, v in list(leaves(base)):
            if isinstance(v, bool):
                continue
            for m in STRINGS if isinstance(v, str) else NUMBERS if isinstance(v, (int, float)) else []:
                doc = json.loads(json.dumps(base))
                set_path(doc, path, m)
                r.run(argv, f"{name} {argv[0]} {'.'.join(map(str, path))}={m!r}", dump(doc))


def flags(r, work):
    sim = work / "sim"
    r.run(["multiaperture", "simulate", str(EX / "tombo.toml"), "--scene", SCENE, "--out", str(sim)], "setup")
    for base in FLAG_CASES:
        base = [a.replace("{sim}", str(sim)) for a in base]
        r.run(base, " ".join(base[:2]) + " BASE")
        for i, tok in enumerate(base[:-1]):
            val = base[i + 1]
            if not tok.startswith("--") or not re.fullmatch(r"[-0-9.:,e]+", val):
                continue
            muts = FLAG_RANGES if val.count(":") == 2 else FLAG_LISTS if "," in val else FLAG_NUMBERS
            for m in muts:
                a = list(base)
                a[i + 1] = m
                r.run(a, f"{' '.join(base[:2])} {tok}={m!r}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(REPO / "target/release/aperture"))
    ap.add_argument("--log", default="mutate-inputs.log")
    ap.add_argument("--only", choices=["designs", "flags"])
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--example", help="only the design cases of this example file")
    a = ap.parse_args()
    work = pathlib.Path(tempfile.mkdtemp(prefix="mutate-work"))
    with open(a.log, "w") as log:
        r = Runner(pathlib.Path(a.bin).resolve(), log, a.timeout)
        if a.only in (None, "designs"):
            designs(r, a.example)
        if a.only in (None, "flags"):
            flags(r, work)
    shutil.rmtree(work, ignore_errors=True)
    print(f"{r.findings} finding(s); every run in {a.log}")
    sys.exit(1 if r.findings else 0)


if __name__ == "__main__":
    main()
