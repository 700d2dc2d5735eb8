#!/usr/bin/env python3
"""The whole process, side by side in one run: `wbv` reading a CSV record and
writing its results, against scipy/pandas doing the same computation.
Each side runs as its own process; wall time and peak resident memory
(GNU time's %M of the child) are printed for both, with the ratios.

    python3 benches/scripts/whole_process.py [--wbv target/release/wbv] [--samples 1000000]
        [--hours 1] [--repeats 3] [--skip-iso2631]

Each timing is the shortest of --repeats runs of that side (the spread of the
runs follows it in brackets): on a shared 2-core machine one run of the same
binary can take 1.5x another.

Work:
  simulate   20-DoF chain (benches/scripts/chain_24dof.py rule, 20 bodies), N
             samples of seat acceleration at 1 kHz, one output (top body z):
             `wbv simulate --format csv > file` against scipy.signal.lsim's
             computation alone (first-order hold, the same state space).
  simulate24 all 24 outputs of fixtures/models/chain_24dof.json, N samples,
             and the same with a record 4x longer (the memory should not grow).
  iso2631    a 3-axis seat record (t, ax, ay, az) of --hours at 1 kHz:
             `wbv iso2631` (the 3-axis form when the binary has it, else one
             run per column) against pandas.read_csv + scipy.signal.sosfilt
             (Wd x, y; Wk z; 4 sections each) + numpy a_w, VDV, 1 s MTVV.

Output files of wbv are compared between two runs (byte-identical), and
every number of the simulate output is re-parsed to check it round-trips.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
from chain_24dof import chain  # noqa: E402


TIME = "/usr/bin/time"


def run(cmd, stdout_path=None):
    """Runs `cmd` as a child; returns (wall s, peak RSS MB, stdout bytes or None).

    The peak resident memory is the command's own, from GNU time (`%M`):
    the rusage of a child forked from this interpreter would count the
    interpreter's pages it held before its exec (hundreds of MB here)."""
    rss_file = tempfile.NamedTemporaryFile(suffix=".rss", delete=False).name
    wrapped = [TIME, "-f", "%M", "-o", rss_file, *cmd] if os.path.exists(TIME) else cmd
    out = open(stdout_path, "wb") if stdout_path else subprocess.PIPE
    t0 = time.perf_counter()
    p = subprocess.run(wrapped, stdout=out, stderr=subprocess.PIPE)
    wall = time.perf_counter() - t0
    if stdout_path:
        out.close()
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {p.stderr.decode()}")
    try:
        rss_mb = float(open(rss_file).read().split()[-1]) / 1024.0
    except (OSError, ValueError, IndexError):
        rss_mb = float("nan")
    os.unlink(rss_file)
    return wall, rss_mb, None if stdout_path else p.stdout


PY_SIMULATE = r"""
import json, sys, time, resource
import numpy as np, pandas as pd, scipy.signal
m = json.load(open(sys.argv[1])); csv = sys.argv[2]; out = sys.argv[3]
t0 = time.perf_counter()
d = pd.read_csv(csv).to_numpy()
t_read = time.perf_counter() - t0
names = [b["name"] for b in m["bodies"]]
n = len(names)
M = np.diag([b["mass"] for b in m["bodies"]])
K = np.zeros((n, n)); C = np.zeros((n, n)); kb = np.zeros(n)
for e in m["elements"]:
    a, b = e["between"]; i = names.index(a)
    K[i, i] += e["k"]; C[i, i] += e["c"]
    if b in names:
        j = names.index(b); K[j, j] += e["k"]; C[j, j] += e["c"]
        K[i, j] -= e["k"]; K[j, i] -= e["k"]; C[i, j] -= e["c"]; C[j, i] -= e["c"]
    else:
        kb[i] += e["k"]
Mi = np.linalg.inv(M)
r = np.linalg.solve(K, kb)
A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
B = np.concatenate([np.zeros(n), -r]).reshape(-1, 1)
outs = list(range(n)) if out == "all" else [names.index(out.split(".")[0])]
Cout = A[[n + j for j in outs], :]
t, u = d[:, 0] - d[0, 0], d[:, 1]
t0 = time.perf_counter()
_, y, _ = scipy.signal.lsim((A, B, Cout, np.zeros((len(outs), 1))), u, t, interp=True)
t_lsim = time.perf_counter() - t0
print(json.dumps({"read_s": t_read, "lsim_s": t_lsim, "last": float(np.ravel(y)[-1])}))
"""

PY_ISO = r"""
import json, sys, time
import numpy as np, pandas as pd, scipy.signal as sps
csv = sys.argv[1]
def stage_sos(fs):
    # Wk and Wd (ISO 2631-1 Annex A): high pass, low pass, a-v transition,
    # upward step; each analog biquad by the bilinear transform.
    def bq(b, a):
        z, p, k = sps.tf2zpk(b, a)
        return sps.zpk2sos(*sps.bilinear_zpk(z, p, k, fs))
    def w(f):
        return 2 * np.pi * f
    def chainsos(f1, f2, f3, f4, q4, f5, q5, f6, q6):
        s = [bq([1, 0, 0], [1, w(f1) / 0.7071067811865476, w(f1) ** 2]),
             bq([w(f2) ** 2], [1, w(f2) / 0.7071067811865476, w(f2) ** 2])]
        s.append(bq([w(f4) ** 2 / w(f3), w(f4) ** 2], [1, w(f4) / q4, w(f4) ** 2]))
        if f5 is not None:
            s.append(bq(np.array([1, w(f5) / q5, w(f5) ** 2]) * (w(f6) / w(f5)) ** 2,
                        [1, w(f6) / q6, w(f6) ** 2]))
        return np.vstack(s)
    wk = chainsos(0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91)
    wd = chainsos(0.4, 100, 2.0, 2.0, 0.63, None, None, None, None)
    return wk, wd
t0 = time.perf_counter()
d = pd.read_csv(csv)
fs = 1.0 / (d["t"].iloc[1] - d["t"].iloc[0])
wk, wd = stage_sos(fs)
res = {}
for axis, sos in (("ax", wd), ("ay", wd), ("az", wk)):
    y = sps.sosfilt(sos, d[axis].to_numpy())
    y2 = y * y
    a_w = float(np.sqrt(y2.mean()))
    vdv = float((np.sum(y2 * y2) / fs) ** 0.25)
    win = int(round(fs))
    c = np.concatenate([[0.0], np.cumsum(y2)])
    mtvv = float(np.sqrt(((c[win:] - c[:-win]) / win).max()))
    res[axis] = {"a_w": a_w, "vdv": vdv, "mtvv": mtvv}
res["total_s"] = time.perf_counter() - t0
print(json.dumps(res))
"""


def digits(text):
    """The significant digits of a decimal number as printed."""
    mantissa = text.lstrip("+-").lower().split("e")[0].replace(".", "")
    return mantissa.strip("0") or "0"


def shortest(text):
    """Whether `text` is a finite number printed in no more digits than the
    shortest spelling that reads back as the same double (Python's repr), and
    about as long (no runs of leading zeros: `2.3e-20`, not `0.000…023`)."""
    v = float(text)
    return (np.isfinite(v) and len(digits(text)) <= len(digits(repr(v)))
            and len(text) <= len(repr(v)) + 3)


def py(code, *args):
    return [sys.executable, "-c", code, *args]


def write_seat(path, n, fs, seed=1):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal(n)
    t = np.arange(n) / fs
    with open(path, "w") as f:
        f.write("t,a\n")
        for i in range(0, n, 100_000):
            rows = np.column_stack([t[i : i + 100_000], a[i : i + 100_000]])
            np.savetxt(f, rows, fmt=["%.6f", "%.17g"], delimiter=",")


def write_seat3(path, n, fs, seed=2):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    with open(path, "w") as f:
        f.write("t,ax,ay,az\n")
        for i in range(0, n, 200_000):
            k = min(200_000, n - i)
            rows = np.column_stack([t[i : i + k], rng.standard_normal((k, 3)) * [0.3, 0.3, 0.6]])
            np.savetxt(f, rows, fmt=["%.6f", "%.6g", "%.6g", "%.6g"], delimiter=",")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wbv", default=os.path.join(ROOT, "target", "release", "wbv"))
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-iso2631", action="store_true")
    args = ap.parse_args()
    wbv, n, fs = args.wbv, args.samples, 1000.0
    started = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    print(f"started {started}, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory(prefix="wbv-whole-") as tmp:
        measure(args, wbv, n, fs, tmp)
    ended = time.strftime("%H:%M:%S UTC", time.gmtime())
    print(f"ended {ended}, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def spread(times):
    return f"[{min(times):.3f}-{max(times):.3f} s over {len(times)}]"


def measure(args, wbv, n, fs, tmp):
    import json

    reps = max(1, args.repeats)

    m20 = os.path.join(tmp, "chain20.json")
    json.dump(chain(20), open(m20, "w"))
    m24 = os.path.join(ROOT, "fixtures", "models", "chain_24dof.json")
    seat = os.path.join(tmp, "seat.csv")
    seat4 = os.path.join(tmp, "seat4.csv")
    write_seat(seat, n, fs)
    write_seat(seat4, 4 * n, fs)
    print(f"records: {n} and {4 * n} samples at {fs:g} Hz ({os.path.getsize(seat) / 1e6:.1f} MB)")

    # simulate, 20-DoF chain, one output
    out = os.path.join(tmp, "out20.csv")
    sim20 = [wbv, "simulate", m20, "--accel", seat, "--output", "b19.z", "--format", "csv"]
    runs = [run(sim20, out + f".{k}") for k in range(max(2, reps))]
    w1s, r1 = [w for w, _, _ in runs], max(r for _, r, _ in runs)
    same = open(out + ".0", "rb").read() == open(out + ".1", "rb").read()
    nums = np.loadtxt(out + ".0", delimiter=",", skiprows=1, dtype=str)
    roundtrip = all(shortest(s) for s in nums[:, 1])
    pys = [run(py(PY_SIMULATE, m20, seat, "b19.z")) for _ in range(reps)]
    lsim = [json.loads(d)["lsim_s"] for _, _, d in pys]
    pyr = json.loads(pys[0][2])
    w_py, r_py = pys[0][0], max(r for _, r, _ in pys)
    best = min(w1s)
    print(f"simulate 20-DoF, 1 output: wbv whole process {best:.3f} s {spread(w1s)}, peak RSS "
          f"{r1:.1f} MB; scipy lsim alone {min(lsim):.3f} s {spread(lsim)} (pandas read "
          f"{pyr['read_s']:.3f} s, process {w_py:.2f} s, peak RSS {r_py:.0f} MB); "
          f"ratio lsim/wbv {min(lsim) / best:.1f}x")
    print(f"  output byte-identical between runs: {same}; every number in its shortest "
          f"round-trip spelling: {roundtrip}")

    # simulate, 24 outputs
    out24 = os.path.join(tmp, "out24.csv")
    sim24 = [wbv, "simulate", m24, "--accel", seat, "--format", "csv"]
    runs = [run(sim24, out24) for _ in range(reps)]
    w24s, r24 = [w for w, _, _ in runs], max(r for _, r, _ in runs)
    # The 4x record's output (2 GB) goes to /dev/null: only its memory matters.
    w24b, r24b, _ = run([wbv, "simulate", m24, "--accel", seat4, "--format", "csv"], os.devnull)
    print(f"simulate 24-DoF, 24 outputs: {min(w24s):.3f} s {spread(w24s)}, peak RSS {r24:.1f} MB; "
          f"4x record {w24b:.3f} s, peak RSS {r24b:.1f} MB (+{r24b - r24:.1f} MB); "
          f"output {os.path.getsize(out24) / 1e6:.0f} MB")

    if not args.skip_iso2631:
        seat3 = os.path.join(tmp, "seat3.csv")
        n3 = int(args.hours * 3600 * fs)
        write_seat3(seat3, n3, fs)
        size = os.path.getsize(seat3) / 1e6
        help_text = subprocess.run([wbv, "iso2631", "--help"], capture_output=True, text=True).stdout
        if "--x" in help_text:
            cmds = [[wbv, "iso2631", seat3, "--x", "ax", "--y", "ay", "--z", "az", "--format", "json"]]
            form = "3-axis command"
        else:
            cmds = [[wbv, "iso2631", seat3, "--column", col, "--weighting", w, "--format", "json"]
                    for col, w in (("ax", "wd"), ("ay", "wd"), ("az", "wk"))]
            form = "three runs, one per column"
        wis, ri = [], 0.0
        for _ in range(reps):
            runs = [run(c) for c in cmds]
            wis.append(sum(w for w, _, _ in runs))
            ri = max([ri] + [r for _, r, _ in runs])
        pys = [run(py(PY_ISO, seat3)) for _ in range(reps)]
        tps = [json.loads(d)["total_s"] for _, _, d in pys]
        wp, rp = pys[0][0], max(r for _, r, _ in pys)
        print(f"iso2631 {args.hours:g} h 3-axis ({size:.0f} MB, {form}): wbv {min(wis):.3f} s "
              f"{spread(wis)}, peak RSS {ri:.1f} MB; pandas+sosfilt+numpy {min(tps):.3f} s "
              f"{spread(tps)} in the process ({wp:.2f} s whole, peak RSS {rp:.0f} MB); "
              f"ratio {min(tps) / min(wis):.1f}x")


if __name__ == "__main__":
    main()
