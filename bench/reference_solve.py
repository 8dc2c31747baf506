#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""A straightforward numpy reference of `kiip solve`'s job, for docs/performance.md.

usage: /usr/bin/python3 bench/reference_solve.py TAKE.c3d MARKERSET --gym START:END
           [--joints OUT.csv] [--vectorised] [--compare KIIP_JOINTS.csv]

What it does, the textbook way:
  * reads an Intel float C3D (header, POINT:LABELS, the 3D data; NaN where a point's
    residual is negative or it is (0, 0, 0)), in the file's units and axes;
  * calibration: the base pose is the first frame of the gym range with every marker of the
    marker set visible; each limb's marker template is its base-pose markers; per gym frame
    each limb is fitted to its template by Kabsch (SVD) when >= 3 of its markers are seen;
    each FullBody joint centre is found by SCoRE (Ehrig et al. 2006): the least-squares
    point c_p in the parent limb and c_c in the child limb with R_p c_p + t_p = R_c c_c + t_c
    over the gym frames;
  * solve: per frame, Kabsch per limb, each joint at the mean of its two limbs' estimates
    (or the one limb that was fitted).

Only the compute (calibration + solve) is timed; reading and writing are not. By default the
per-frame loop is plain Python over frames and limbs with one numpy SVD per fit (what one
writes first); --vectorised fits every frame of a limb in one batched numpy SVD call.
It prints `compute: X s wall, Y s cpu (...)`: wall and CPU time (process_time) of the
compute; numpy's BLAS is held to one thread, as one kiip solve uses one core.
"""
import argparse
import os
import struct
import sys
import time

# One core, as one kiip solve: no BLAS thread pool (set before numpy loads).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

# FullBody's joints: (name, parent limb, child limb), in kiip's order
# (include/kiip/topology/presets.hpp).
JOINTS = [
    ("waist", "lower_torso", "upper_torso"),
    ("neck", "upper_torso", "head"),
    ("sternoclavicular_l", "upper_torso", "clavicle_l"),
    ("shoulder_l", "clavicle_l", "upper_arm_l"),
    ("elbow_l", "upper_arm_l", "lower_arm_l"),
    ("wrist_l", "lower_arm_l", "hand_l"),
    ("sternoclavicular_r", "upper_torso", "clavicle_r"),
    ("shoulder_r", "clavicle_r", "upper_arm_r"),
    ("elbow_r", "upper_arm_r", "lower_arm_r"),
    ("wrist_r", "lower_arm_r", "hand_r"),
    ("hip_l", "lower_torso", "upper_leg_l"),
    ("knee_l", "upper_leg_l", "lower_leg_l"),
    ("ankle_l", "lower_leg_l", "foot_l"),
    ("hip_r", "lower_torso", "upper_leg_r"),
    ("knee_r", "upper_leg_r", "lower_leg_r"),
    ("ankle_r", "lower_leg_r", "foot_r"),
]


def read_c3d(path):
    """(rate, labels, xyz[frames, points, 3]) of an Intel float C3D file."""
    data = open(path, "rb").read()
    param_block = data[0]
    points, analog, first, last = struct.unpack_from("<hhhh", data, 2)
    scale, = struct.unpack_from("<f", data, 12)
    data_start, = struct.unpack_from("<h", data, 16)
    analog_per_frame, = struct.unpack_from("<h", data, 18)
    rate, = struct.unpack_from("<f", data, 20)
    if scale >= 0:
        sys.exit("reference_solve.py reads float C3D files only")
    # Parameters: find POINT:LABELS (and LABELS2, ...).
    at = (param_block - 1) * 512 + 4
    groups, params = {}, {}
    while True:
        name_len, group = struct.unpack_from("<bb", data, at)
        if name_len == 0:
            break
        name = data[at + 2:at + 2 + abs(name_len)].decode("ascii", "replace").upper()
        next_at = at + 2 + abs(name_len)
        offset, = struct.unpack_from("<h", data, next_at)
        if group < 0:
            groups[-group] = name
        else:
            q = next_at + 2
            kind, dims = struct.unpack_from("<bb", data, q)
            shape = list(data[q + 2:q + 2 + dims])
            params[(group, name)] = (kind, shape, q + 2 + dims)
        if offset == 0:
            break
        at = next_at + offset
    point_group = next(g for g, n in groups.items() if n == "POINT")
    labels = []
    for key in ["LABELS"] + ["LABELS%d" % i for i in range(2, 10)]:
        if (point_group, key) not in params:
            continue
        kind, shape, q = params[(point_group, key)]
        width, count = shape[0], (shape[1] if len(shape) > 1 else 1)
        for i in range(count):
            labels.append(data[q + i * width:q + (i + 1) * width].decode("ascii").strip())
    labels = labels[:points]
    frames = last - first + 1
    words = points * 4 + analog_per_frame * analog  # analog: samples per frame in header
    raw = np.frombuffer(data, dtype="<f4", count=frames * (points * 4 + analog),
                        offset=(data_start - 1) * 512)
    raw = raw.reshape(frames, -1)[:, :points * 4].reshape(frames, points, 4).astype(np.float64)
    xyz = raw[:, :, :3].copy()
    residual = raw[:, :, 3]
    missing = (residual < 0) | np.all(xyz == 0, axis=2)
    xyz[missing] = np.nan
    del words
    return float(rate), labels, xyz


def read_marker_set(path):
    limbs = {}
    for line in open(path):
        line = line.split("#", 1)[0].strip()
        if not line or ":" not in line:
            continue
        limb, rest = line.split(":", 1)
        limbs[limb.strip()] = rest.split()
    return limbs


def kabsch(template, points):
    """R, t with R @ template_i + t ~ points_i (rows), least squares."""
    mt = template.mean(axis=0)
    mp = points.mean(axis=0)
    h = (template - mt).T @ (points - mp)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, mp - r @ mt


def fit_frame(frame, limb_columns, templates):
    """Per limb: (R, t) or None when fewer than 3 markers are seen."""
    out = {}
    for limb, cols in limb_columns.items():
        pts = frame[cols]
        seen = ~np.isnan(pts[:, 0])
        if seen.sum() < 3:
            out[limb] = None
            continue
        out[limb] = kabsch(templates[limb][seen], pts[seen])
    return out


def kabsch_batched(template, points):
    """kabsch over a batch: template [m, 3], points [n, m, 3] (NaN rows unseen)."""
    seen = ~np.isnan(points[:, :, 0])
    count = seen.sum(axis=1)
    w = seen[:, :, None].astype(np.float64)
    p = np.where(seen[:, :, None], points, 0.0)
    tt = np.broadcast_to(template, points.shape) * w
    n = np.maximum(count, 1)[:, None]
    mt = tt.sum(axis=1) / n
    mp = p.sum(axis=1) / n
    h = np.einsum("nmi,nmj->nij", (tt - mt[:, None, :]) * w, (p - mp[:, None, :]) * w)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.transpose(vt, (0, 2, 1)) @ np.transpose(u, (0, 2, 1))))
    dm = np.tile(np.eye(3), (len(d), 1, 1))
    dm[:, 2, 2] = d
    r = np.transpose(vt, (0, 2, 1)) @ dm @ np.transpose(u, (0, 2, 1))
    t = mp - np.einsum("nij,nj->ni", r, mt)
    ok = count >= 3
    return r, t, ok


def score(fits_p, fits_c):
    """SCoRE: c_p, c_c minimising sum |R_p c_p + t_p - R_c c_c - t_c|^2."""
    a_rows, b_rows = [], []
    for fp, fc in zip(fits_p, fits_c):
        if fp is None or fc is None:
            continue
        a_rows.append(np.hstack([fp[0], -fc[0]]))
        b_rows.append(fc[1] - fp[1])
    a = np.vstack(a_rows)
    b = np.concatenate(b_rows)
    x, *_ = np.linalg.lstsq(a, b, rcond=None)
    return x[:3], x[3:]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("take")
    ap.add_argument("markerset")
    ap.add_argument("--gym", required=True)
    ap.add_argument("--joints")
    ap.add_argument("--vectorised", action="store_true")
    ap.add_argument("--compare")
    args = ap.parse_args()

    rate, labels, xyz = read_c3d(args.take)
    limbs = read_marker_set(args.markerset)
    index = {l: i for i, l in enumerate(labels)}
    limb_columns = {limb: np.array([index[m] for m in ms]) for limb, ms in limbs.items()}
    all_columns = np.concatenate(list(limb_columns.values()))
    start, end = (float(v) for v in args.gym.split(":"))
    g0 = int(np.ceil(start * rate - 1e-9))
    g1 = min(int(np.ceil(end * rate - 1e-9)), len(xyz))
    frames = len(xyz)

    t0 = time.perf_counter()
    c0 = time.process_time()
    # Calibration.
    base = next(k for k in range(g0, g1) if not np.isnan(xyz[k, all_columns, 0]).any())
    templates = {limb: xyz[base, cols] for limb, cols in limb_columns.items()}
    centres = {}
    if args.vectorised:
        batched = {limb: kabsch_batched(templates[limb], xyz[g0:g1, cols])
                   for limb, cols in limb_columns.items()}
        for name, parent, child in JOINTS:
            rp, tp, okp = batched[parent]
            rc, tc, okc = batched[child]
            ok = okp & okc
            a = np.concatenate([rp[ok], -rc[ok]], axis=2).reshape(-1, 6)
            b = (tc[ok] - tp[ok]).reshape(-1)
            x, *_ = np.linalg.lstsq(a, b, rcond=None)
            centres[name] = (x[:3], x[3:])
    else:
        gym_fits = [fit_frame(xyz[k], limb_columns, templates) for k in range(g0, g1)]
        for name, parent, child in JOINTS:
            centres[name] = score([f[parent] for f in gym_fits], [f[child] for f in gym_fits])
    t1 = time.perf_counter()
    c1 = time.process_time()
    # Solve.
    joints = np.full((frames, len(JOINTS), 3), np.nan)
    if args.vectorised:
        batched = {limb: kabsch_batched(templates[limb], xyz[:, cols])
                   for limb, cols in limb_columns.items()}
        for j, (name, parent, child) in enumerate(JOINTS):
            cp, cc = centres[name]
            rp, tp, okp = batched[parent]
            rc, tc, okc = batched[child]
            ep = np.einsum("nij,j->ni", rp, cp) + tp
            ec = np.einsum("nij,j->ni", rc, cc) + tc
            both = okp & okc
            joints[both, j] = 0.5 * (ep[both] + ec[both])
            joints[okp & ~okc, j] = ep[okp & ~okc]
            joints[okc & ~okp, j] = ec[okc & ~okp]
    else:
        for k in range(frames):
            fits = fit_frame(xyz[k], limb_columns, templates)
            for j, (name, parent, child) in enumerate(JOINTS):
                fp, fc = fits[parent], fits[child]
                cp, cc = centres[name]
                est = []
                if fp is not None:
                    est.append(fp[0] @ cp + fp[1])
                if fc is not None:
                    est.append(fc[0] @ cc + fc[1])
                if est:
                    joints[k, j] = np.mean(est, axis=0)
    t2 = time.perf_counter()
    c2 = time.process_time()
    print("frames: %d at %g Hz, gym frames %d to %d, base pose %d" % (frames, rate, g0, g1, base))
    print("compute: %.4f s wall, %.4f s cpu (cpu: calibration %.4f s, solve %.4f s), %s"
          % (t2 - t0, c2 - c0, c1 - c0, c2 - c1, "vectorised" if args.vectorised else "loop"))
    if args.joints:
        with open(args.joints, "w") as out:
            out.write("frame,time," + ",".join("%s.%s" % (n, a) for n, _, _ in JOINTS for a in "xyz") + "\n")
            for k in range(frames):
                cells = ["" if np.isnan(v) else repr(float(v)) for v in joints[k].reshape(-1)]
                out.write("%d,%r,%s\n" % (k, k / rate, ",".join(cells)))
    if args.compare:
        kiip = np.genfromtxt(args.compare, delimiter=",", skip_header=1)[:, 2:].reshape(frames, -1, 3)
        d = np.linalg.norm(kiip - joints, axis=2)
        print("vs %s: median %.3f, mean %.3f, 95th percentile %.3f (file units) over %d joint-frames"
              % (args.compare, np.nanmedian(d), np.nanmean(d), np.nanpercentile(d, 95),
                 int(np.sum(~np.isnan(d)))))


if __name__ == "__main__":
    main()
