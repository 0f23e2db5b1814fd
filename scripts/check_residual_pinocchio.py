#!/usr/bin/env python3
"""Independent check of Poise's balance residual with Pinocchio.

    python3 scripts/check_residual_pinocchio.py OUT_DIR [--frame F] [--rtol R] [--atol-pct A] [--atol-nm B]

OUT_DIR is what `poise plan ... --out OUT_DIR` wrote. The check uses only the interchange files:
model.urdf (Pinocchio's URDF parser, its own kinematics and dynamics), motion.csv (positions,
velocities, accelerations, contact forces) and result.json (Poise's per-frame residuals).

For each checked frame (all frames by default):
1. The configuration: every non-base joint from its CSV column by name (a `continuous` joint is
   (cos, sin) in Pinocchio's q). The floating base, a chain of 3 prismatic and 3 revolute joints
   in model.urdf that the CSV gives as the root link's world pose (base_x.., base_q..), is solved
   for: Newton on the SE(3) error of the root link's pose (any solution gives the same root pose,
   and the bodies below depend only on that). Velocities and accelerations of the base joints
   follow from the CSV's world linear/angular velocity and their time derivatives (base_v*,
   base_w*, base_a*, base_alpha*) through the 6x6 base Jacobian in LOCAL_WORLD_ALIGNED axes:
   v = J qd, a_classical = J qdd + (a_classical with qdd_base = 0).
2. Pinocchio's centroidal momentum rate dhG (about the centre of mass c, world axes).
3. Residual: force r_f = sum f + m g - m c'' (= sum f + m g - dhG.linear), as % of body weight;
   moment r_m = sum (p - c) x f - dL_G/dt, with p the world position of the contact-point link
   (Pinocchio's frame of `<effector>_cp_<k>`) and f from the CSV's `<link>_f{x,y,z}`.
4. |r_f| and |r_m| against result.json's per_frame.final.force_residual_pct_weight and
   moment_residual_nm for that frame.

Tolerance: |pinocchio - poise| <= rtol * |poise| + atol. motion.csv prints 9 decimals, so the
inputs carry rounding errors of up to 5e-10 (rad, m, m/s, N ...); the absolute floors
(default 1e-6 % of body weight and 1e-6 N m) cover what that rounding can change in the
residual. Exits 1 when a checked frame is outside the tolerance, 2 on unusable input.
"""

import argparse
import csv
import json
import math
import os
import sys

import numpy as np
import pinocchio as pin


def fail(msg, code=2):
    print(f"check_residual_pinocchio: {msg}", file=sys.stderr)
    sys.exit(code)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("out_dir")
    ap.add_argument("--frame", type=int, default=None, help="check only this frame (0-based)")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol-pct", type=float, default=1e-6, help="absolute floor, %% of weight")
    ap.add_argument("--atol-nm", type=float, default=1e-6, help="absolute floor, N m")
    args = ap.parse_args()

    urdf = os.path.join(args.out_dir, "model.urdf")
    csv_path = os.path.join(args.out_dir, "motion.csv")
    res_path = os.path.join(args.out_dir, "result.json")
    for p in (urdf, csv_path, res_path):
        if not os.path.isfile(p):
            fail(f"{p}: no such file")

    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    with open(csv_path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, rows = rows[0], [[float(x) for x in r] for r in rows[1:]]
    col = {name: i for i, name in enumerate(header)}
    with open(res_path) as fh:
        result = json.load(fh)
    per_frame = result["per_frame"]["final"]
    poise_force = per_frame["force_residual_pct_weight"]
    poise_moment = per_frame["moment_residual_nm"]
    if len(rows) != len(poise_force):
        fail(f"motion.csv has {len(rows)} rows, result.json {len(poise_force)} frames")

    # Joints: CSV columns by name; the rest must be the 6 base joints, a chain from the world.
    base, body = [], []
    for jid in range(1, model.njoints):
        name = model.names[jid]
        (body if name in col else base).append(jid)
    if len(base) != 6:
        fail(f"expected 6 floating-base joints without a CSV column, found {[model.names[j] for j in base]}")
    root_joint = base[-1]
    for a, b in zip(base, base[1:]):
        if model.parents[b] != a:
            fail("the base joints are not a chain")
    base_v = [model.joints[j].idx_v for j in base]
    for j in base + body:
        if model.joints[j].nv != 1:
            fail(f"joint {model.names[j]} has {model.joints[j].nv} dofs, expected 1")

    links = [h[: -len("_fx")] for h in header if h.endswith("_fx")]
    frame_ids = {}
    for link in links:
        if not model.existFrame(link):
            fail(f"model.urdf has no link {link} (a force column of motion.csv)")
        frame_ids[link] = model.getFrameId(link)

    weight = pin.computeTotalMass(model) * np.linalg.norm(model.gravity.linear)
    LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def set_joint(q, jid, theta):
        jm = model.joints[jid]
        if jm.nq == 2:  # continuous: (cos, sin)
            q[jm.idx_q], q[jm.idx_q + 1] = math.cos(theta), math.sin(theta)
        else:
            q[jm.idx_q] = theta

    def solve_base(q, target):
        """Newton on the root link's pose; q holds the body joints already."""
        for _ in range(50):
            pin.forwardKinematics(model, data, q)
            err = pin.log6(data.oMi[root_joint].actInv(target)).vector
            if np.linalg.norm(err) < 1e-13:
                return q
            pin.computeJointJacobians(model, data, q)
            J = pin.getJointJacobian(model, data, root_joint, pin.ReferenceFrame.LOCAL)[:, base_v]
            dv = np.zeros(model.nv)
            dv[base_v] = np.linalg.solve(J, err)
            q = pin.integrate(model, q, dv)
        fail("the base pose did not converge")

    frames = range(len(rows)) if args.frame is None else [args.frame]
    worst = (0.0, None)
    failures = 0
    q = pin.neutral(model)
    for f in frames:
        if not 0 <= f < len(rows):
            fail(f"frame {f} out of range (0..{len(rows) - 1})")
        r = rows[f]
        v = np.zeros(model.nv)
        a = np.zeros(model.nv)
        for jid in body:
            name = model.names[jid]
            set_joint(q, jid, r[col[name]])
            v[model.joints[jid].idx_v] = r[col["v_" + name]]
            a[model.joints[jid].idx_v] = r[col["a_" + name]]
        quat = pin.Quaternion(r[col["base_qw"]], r[col["base_qx"]], r[col["base_qy"]], r[col["base_qz"]])
        quat.normalize()
        target = pin.SE3(quat.matrix(), np.array([r[col["base_x"]], r[col["base_y"]], r[col["base_z"]]]))
        q = solve_base(q, target)
        pin.computeJointJacobians(model, data, q)
        J = pin.getJointJacobian(model, data, root_joint, LWA)[:, base_v]
        vel = np.array([r[col[k]] for k in ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")])
        v[base_v] = np.linalg.solve(J, vel)
        acc = np.array([r[col[k]] for k in ("base_ax", "base_ay", "base_az", "base_alphax", "base_alphay", "base_alphaz")])
        pin.forwardKinematics(model, data, q, v, a)  # base accelerations still 0: the drift
        drift = pin.getClassicalAcceleration(model, data, root_joint, LWA).vector
        a[base_v] = np.linalg.solve(J, acc - drift)
        # Check the reconstruction: the root link's velocity and acceleration as in the CSV.
        pin.forwardKinematics(model, data, q, v, a)
        rv = pin.getVelocity(model, data, root_joint, LWA).vector
        ra = pin.getClassicalAcceleration(model, data, root_joint, LWA).vector
        if np.abs(rv - vel).max() > 1e-9 * (1 + np.abs(vel).max()) or np.abs(ra - acc).max() > 1e-9 * (1 + np.abs(acc).max()):
            fail(f"frame {f}: base velocity/acceleration reconstruction failed")

        pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
        com = data.com[0].copy()
        dhg = data.dhg
        pin.updateFramePlacements(model, data)
        fsum = np.zeros(3)
        msum = np.zeros(3)
        for link in links:
            force = np.array([r[col[link + "_fx"]], r[col[link + "_fy"]], r[col[link + "_fz"]]])
            p = data.oMf[frame_ids[link]].translation
            fsum += force
            msum += np.cross(p - com, force)
        m = pin.computeTotalMass(model)
        rf = fsum + m * model.gravity.linear - dhg.linear
        rm = msum - dhg.angular
        force_pct = 100.0 * np.linalg.norm(rf) / weight
        moment = np.linalg.norm(rm)
        df = abs(force_pct - poise_force[f])
        dm = abs(moment - poise_moment[f])
        ok_f = df <= args.rtol * abs(poise_force[f]) + args.atol_pct
        ok_m = dm <= args.rtol * abs(poise_moment[f]) + args.atol_nm
        rel = max(df / max(abs(poise_force[f]), 1e-300), dm / max(abs(poise_moment[f]), 1e-300))
        if rel > worst[0]:
            worst = (rel, f)
        if not (ok_f and ok_m) or args.frame is not None:
            print(
                f"frame {f} (t = {r[0]:.4f} s): force residual pinocchio {force_pct:.9f} % vs poise "
                f"{poise_force[f]:.9f} % (diff {df:.2e}); moment residual pinocchio {moment:.9f} N m vs "
                f"poise {poise_moment[f]:.9f} N m (diff {dm:.2e}){'' if ok_f and ok_m else '  MISMATCH'}"
            )
        if not (ok_f and ok_m):
            failures += 1
    n = len(frames)
    print(
        f"pinocchio {pin.__version__}: {n - failures} of {n} frames agree with result.json "
        f"(nq {model.nq}, nv {model.nv}, {len(links)} contact points, mass {pin.computeTotalMass(model):.3f} kg); "
        f"largest relative difference {worst[0]:.2e}" + (f" at frame {worst[1]}" if worst[1] is not None else "")
    )
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
