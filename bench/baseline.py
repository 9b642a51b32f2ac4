#!/usr/bin/python3
"""Python reference baseline for configs/walk_study.ini.

The same job as `out/bin/mocaprender configs/walk_study.ini`, written the way
a researcher would in the standard Python stack (numpy, scikit-learn,
matplotlib, ffmpeg):

  * parse data/cmu/subjects/07/07.asf and the AMC files (pure Python/numpy),
    resample 120 -> 30 fps by time (linear; frame k at time k/30 s);
  * features: all 62 DOFs except root TX, TZ (60 columns, degrees);
    training matrix = 07_02 ... 07_11 stacked, test = 07_01;
  * sklearn PCA (fit once at r = 10; r = 2, 5, 10 reconstruct with the
    leading r components: identical to refitting per r, the SVD is nested),
    sklearn KernelPCA (rbf, gamma = 1/(2 sigma^2), sigma = median pairwise
    distance of the training poses, fit_inverse_transform=True: sklearn's
    learned pre-image; one fit per r = 10, 20), sklearn Isomap (k = 10,
    r = 10, transform() for the test poses, barycentric pre-image from the
    10 nearest training embeddings, LLE weights regularised 1e-3 x trace);
  * errors: RMS joint-angle error (degrees, differences wrapped to +-180, over
    the rotational DOFs) and joint-position RMS (cm, over every bone end incl.
    the root) after FK with the original root TX/TZ put back -> errors.csv;
    error-vs-dimension plot -> errors.png; reconstructed AMC files -> amc/;
  * six-panel 1280x720 30 fps comparison video (original, PCA 2/5/10,
    KPCA 20, Isomap 10) with matplotlib's 3-D axes and FFMpegWriter (libx264).

Prints per-stage wall times and the total. Run from anywhere:

    /usr/bin/python3 bench/baseline.py [-o OUTDIR] [--no-video] [--fps 120]

--fps 120 is the same job at the captures' rate (3,790 training poses;
mocaprender's walk_study.ini with `[data] fps = 120`): the analysis at 120
fps, the video still at 30 fps (every 4th pose, as mocaprender's `[video]
fps = 30` takes them).

OMP_NUM_THREADS / OPENBLAS_NUM_THREADS / MKL_NUM_THREADS default to 2 (the
benchmark machine has 2 cores, and mocaprender uses 2 threads); set them in
the environment to override.
"""
import os
import sys
import time

T_START = time.perf_counter()

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "2")

import argparse  # noqa: E402

import numpy as np  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.animation import FFMpegWriter  # noqa: E402
from mpl_toolkits.mplot3d import Axes3D  # noqa: E402,F401  (registers '3d')
from scipy.spatial.distance import pdist  # noqa: E402
from sklearn.decomposition import PCA, KernelPCA  # noqa: E402
from sklearn.manifold import Isomap  # noqa: E402
from sklearn.neighbors import NearestNeighbors  # noqa: E402

T_IMPORTED = time.perf_counter()

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SUBJ = os.path.join(REPO, "data", "cmu", "subjects", "07")
TRAIN = ["07_%02d" % i for i in range(2, 12)]
TEST = "07_01"
FPS = 30.0        # the analysis' rate (--fps)
VIDEO_FPS = 30.0  # the video's
AXIS = {"x": 0, "y": 1, "z": 2}
ROT = {"rx": 0, "ry": 1, "rz": 2}


# ---------------------------------------------------------------- ASF / AMC

def rot_axis(a, deg):
    """Rotation matrix about axis a (0 = x, 1 = y, 2 = z) by deg degrees."""
    r = np.radians(deg)
    c, s = np.cos(r), np.sin(r)
    if a == 0:
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if a == 1:
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def euler(deg, order):
    """First listed axis applied first: order XYZ -> Rz . Ry . Rx."""
    m = np.eye(3)
    for a, d in zip(order, deg):
        m = rot_axis(a, d) @ m
    return m


class Bone:
    def __init__(self, name):
        self.name = name
        self.dir = np.zeros(3)
        self.length = 0.0
        self.axis = np.zeros(3)
        self.axis_order = [0, 1, 2]
        self.dof = []          # e.g. ["rx", "ry", "rz"] or ["tx", ..., "rz"]
        self.parent = -1
        self.offset = 0        # first column of this bone in the frame vector


def parse_asf(path):
    with open(path) as f:
        lines = [ln.split("#", 1)[0].strip() for ln in f]
    length_unit, deg = 1.0, True
    root = Bone("root")
    bones = [root]
    hierarchy = []
    section, cur = None, None
    for ln in lines:
        if not ln:
            continue
        t = ln.split()
        if t[0].startswith(":"):
            section = t[0][1:].lower()
            continue
        key = t[0].lower()
        if section == "units":
            if key == "length":
                length_unit = float(t[1])
            elif key == "angle":
                deg = t[1].lower().startswith("deg")
        elif section == "root":
            if key == "order":
                root.dof = [x.lower() for x in t[1:]]
            elif key == "axis":
                root.axis_order = [AXIS[ch] for ch in t[1].lower()]
            elif key == "position":
                root.position = np.array([float(x) for x in t[1:4]])
            elif key == "orientation":
                root.axis = np.array([float(x) for x in t[1:4]])
        elif section == "bonedata":
            if key == "begin":
                cur = Bone(None)
            elif key == "end":
                bones.append(cur)
                cur = None
            elif key == "name":
                cur.name = t[1]
            elif key == "direction":
                cur.dir = np.array([float(x) for x in t[1:4]])
            elif key == "length":
                cur.length = float(t[1])
            elif key == "axis":
                cur.axis = np.array([float(x) for x in t[1:4]])
                cur.axis_order = [AXIS[ch] for ch in t[4].lower()]
            elif key == "dof":
                cur.dof = [x.lower() for x in t[1:]]
        elif section == "hierarchy":
            if key not in ("begin", "end"):
                hierarchy.append(t)
    index = {b.name: i for i, b in enumerate(bones)}
    for t in hierarchy:
        for child in t[1:]:
            bones[index[child]].parent = index[t[0]]
    # parents before children (true of CMU's :bonedata order already)
    for i, b in enumerate(bones):
        assert b.parent < i, "bone %s comes before its parent" % b.name
    if not deg:
        for b in bones:
            b.axis = np.degrees(b.axis)
    off = 0
    for b in bones:
        b.offset = off
        off += len(b.dof)
        b.C = euler(b.axis, b.axis_order)
        b.Cinv = b.C.T
    return {"bones": bones, "index": index, "ndof": off,
            "cm_per_unit": 2.54 / length_unit, "deg": deg}


def parse_amc(path, skel):
    """Frames x ndof array, columns in ASF bone order (root, :bonedata order),
    each bone's values in its dof order."""
    bones, index, nd = skel["bones"], skel["index"], skel["ndof"]
    frames = []
    cur = None
    with open(path) as f:
        for ln in f:
            ln = ln.strip()
            if not ln or ln[0] in "#:":
                continue
            t = ln.split()
            if len(t) == 1 and t[0].isdigit():
                cur = np.zeros(nd)
                frames.append(cur)
                continue
            b = bones[index[t[0]]]
            cur[b.offset:b.offset + len(b.dof)] = [float(x) for x in t[1:]]
    data = np.array(frames)
    if not skel["deg"]:
        for b in bones:
            for j, d in enumerate(b.dof):
                if d in ROT:
                    data[:, b.offset + j] = np.degrees(data[:, b.offset + j])
    return data


def resample(data, fps_in, fps_out):
    """Linear in time; output frame k at time k / fps_out."""
    n = data.shape[0]
    nout = int(np.floor((n - 1) / fps_in * fps_out + 1e-9)) + 1
    t = np.arange(nout) * fps_in / fps_out          # in input frames
    i0 = np.minimum(np.floor(t + 1e-9).astype(int), n - 1)
    fr = t - i0
    fr[fr < 1e-9] = 0.0
    i1 = np.minimum(i0 + 1, n - 1)
    return data[i0] + fr[:, None] * (data[i1] - data[i0])


def fk(skel, frames):
    """World positions (frames x bones x 3, cm) of every bone's end.

    Acclaim: W_i = W_parent . C . M . C^-1, M from the dof order (first listed
    applied first), end = parent end + W_i . dir . length; the root at
    (TX, TY, TZ) (its length is 0)."""
    bones = skel["bones"]
    nf = frames.shape[0]
    P = np.zeros((nf, len(bones), 3))
    W = [None] * len(bones)
    for i, b in enumerate(bones):
        M = np.broadcast_to(np.eye(3), (nf, 3, 3)).copy()
        t = np.zeros((nf, 3))
        t[:] = getattr(b, "position", np.zeros(3)) if b.parent < 0 else 0.0
        for j, d in enumerate(b.dof):
            v = frames[:, b.offset + j]
            if d in ROT:
                r = np.radians(v)
                c, s = np.cos(r), np.sin(r)
                R = np.zeros((nf, 3, 3))
                a = ROT[d]
                p, q = [(1, 2), (0, 2), (0, 1)][a]
                R[:, a, a] = 1.0
                R[:, p, p] = c
                R[:, q, q] = c
                if a == 1:      # y: [[c,0,s],[0,1,0],[-s,0,c]]
                    R[:, 0, 2], R[:, 2, 0] = s, -s
                else:           # x, z: [[.., -s], [s, ..]]
                    R[:, p, q], R[:, q, p] = -s, s
                M = R @ M
            elif d in ("tx", "ty", "tz"):
                t[:, "xyz".index(d[1])] = v
        L = b.C @ M @ b.Cinv
        bv = b.dir * b.length
        if b.parent < 0:
            W[i] = L
            P[:, i] = t + L @ bv
        else:
            Wp = W[b.parent]
            W[i] = Wp @ L
            start = P[:, b.parent]
            if b.parent >= 0 and any(d in ("tx", "ty", "tz") for d in b.dof):
                start = start + np.einsum("fij,fj->fi", Wp, t @ b.C.T)
            P[:, i] = start + W[i] @ bv
    return P * skel["cm_per_unit"]


def write_amc(path, skel, frames, amc_line_order):
    bones, index = skel["bones"], skel["index"]
    with open(path, "w") as f:
        f.write(":FULLY-SPECIFIED\n:DEGREES\n")
        for k, fr in enumerate(frames):
            f.write("%d\n" % (k + 1))
            for name in amc_line_order:
                b = bones[index[name]]
                vals = fr[b.offset:b.offset + len(b.dof)]
                f.write(name + " " + " ".join("%.6g" % v for v in vals) + "\n")


def amc_order(path):
    names = []
    with open(path) as f:
        started = False
        for ln in f:
            t = ln.split()
            if not t:
                continue
            if len(t) == 1 and t[0].isdigit():
                if started:
                    break
                started = True
                continue
            if started:
                names.append(t[0])
    return names


def wrap180(d):
    r = np.fmod(d, 360.0)
    r = np.where(r > 180.0, r - 360.0, r)
    return np.where(r <= -180.0, r + 360.0, r)


# --------------------------------------------------------------------- main

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", default=os.path.join(REPO, "out", "bench-tmp", "baseline"),
                    help="output folder (default out/bench-tmp/baseline)")
    ap.add_argument("--no-video", action="store_true", help="skip the video stage")
    ap.add_argument("--fps", type=float, default=30.0,
                    help="the analysis' frame rate (default 30; the captures' is 120)")
    args = ap.parse_args()
    global FPS
    FPS = args.fps
    os.makedirs(os.path.join(args.out, "amc"), exist_ok=True)
    times = [("import", T_IMPORTED - T_START)]

    def stage(name, t0):
        t1 = time.perf_counter()
        times.append((name, t1 - t0))
        return t1

    # ---- load
    t0 = time.perf_counter()
    skel = parse_asf(os.path.join(SUBJ, "07.asf"))
    raw = {m: parse_amc(os.path.join(SUBJ, m + ".amc"), skel) for m in TRAIN + [TEST]}
    mot = {m: resample(d, 120.0, FPS) for m, d in raw.items()}
    root = skel["bones"][0]
    c_tx = root.offset + root.dof.index("tx")
    c_tz = root.offset + root.dof.index("tz")
    feat = [j for j in range(skel["ndof"]) if j not in (c_tx, c_tz)]
    rotcol = np.zeros(skel["ndof"], bool)
    for b in skel["bones"]:
        for j, d in enumerate(b.dof):
            rotcol[b.offset + j] = d in ROT
    Xtr = np.vstack([mot[m][:, feat] for m in TRAIN])
    Xte = mot[TEST][:, feat]
    te_full = mot[TEST]
    t0 = stage("load", t0)

    recon = {}   # (method, r) -> Xhat (test poses x 60)

    # ---- PCA: fit once at r = 10, reconstruct with the leading r components
    pca = PCA(n_components=10, svd_solver="full").fit(Xtr)
    Z = pca.transform(Xte)
    for r in (2, 5, 10):
        recon[("pca", r)] = Z[:, :r] @ pca.components_[:r] + pca.mean_
    t0 = stage("PCA", t0)

    # ---- kernel PCA, Gaussian, sigma = median pairwise distance
    sigma = float(np.median(pdist(Xtr)))
    gamma = 1.0 / (2.0 * sigma * sigma)
    for r in (10, 20):
        kp = KernelPCA(n_components=r, kernel="rbf", gamma=gamma,
                       fit_inverse_transform=True).fit(Xtr)
        recon[("kpca", r)] = kp.inverse_transform(kp.transform(Xte))
    t0 = stage("KPCA", t0)

    # ---- Isomap + barycentric pre-image
    iso = Isomap(n_neighbors=10, n_components=10).fit(Xtr)
    Ytr, Yte = iso.embedding_, iso.transform(Xte)
    nn = NearestNeighbors(n_neighbors=10).fit(Ytr)
    _, idx = nn.kneighbors(Yte)
    Xh = np.empty_like(Xte)
    for q in range(Yte.shape[0]):
        D = Yte[q] - Ytr[idx[q]]                 # k x r
        G = D @ D.T
        tr = np.trace(G)
        G += (1e-3 * tr if tr > 0 else 1.0) * np.eye(G.shape[0])
        w = np.linalg.solve(G, np.ones(G.shape[0]))
        w /= w.sum()
        Xh[q] = w @ Xtr[idx[q]]
    recon[("isomap", 10)] = Xh
    t0 = stage("Isomap", t0)

    # ---- errors (+ CSV)
    P_orig = fk(skel, te_full)
    rows, full = [], {}
    for (meth, r), X in recon.items():
        fr = te_full.copy()                      # root TX/TZ: the original path
        fr[:, feat] = X
        fr[:, rotcol] = wrap180(fr[:, rotcol])
        full[(meth, r)] = fr
        d = wrap180(te_full[:, rotcol] - fr[:, rotcol])
        ang = float(np.sqrt(np.mean(d * d)))
        P = fk(skel, fr)
        e2 = np.sum((P - P_orig) ** 2, axis=2)
        pos = float(np.sqrt(np.mean(e2)))
        mpjpe = float(np.mean(np.sqrt(e2)))
        rows.append((meth, r, ang, pos, mpjpe))
        full[(meth, r, "P")] = P
    with open(os.path.join(args.out, "errors.csv"), "w") as f:
        f.write("method,dim,motion,angle_rms_deg,pos_rms_cm,mpjpe_cm\n")
        for meth, r, ang, pos, mp in rows:
            f.write("%s,%d,%s,%.6f,%.6f,%.6f\n" % (meth, r, TEST, ang, pos, mp))
    t0 = stage("errors", t0)

    # ---- reconstructed AMC files
    order = amc_order(os.path.join(SUBJ, TEST + ".amc"))
    for (meth, r), X in recon.items():
        write_amc(os.path.join(args.out, "amc", "%s_%s_r%d.amc" % (TEST, meth, r)),
                  skel, full[(meth, r)], order)
    t0 = stage("amc", t0)

    # ---- error-vs-dimension plot
    fig, axs = plt.subplots(1, 2, figsize=(10, 4), dpi=100)
    for meth, label in (("pca", "PCA"), ("kpca", "kernel PCA"), ("isomap", "Isomap")):
        pts = sorted((r, a, p) for m, r, a, p, _ in rows if m == meth)
        rs = [x[0] for x in pts]
        axs[0].plot(rs, [x[2] for x in pts], "o-", label=label)
        axs[1].plot(rs, [x[1] for x in pts], "o-", label=label)
    axs[0].set_ylabel("joint-position RMS (cm)")
    axs[1].set_ylabel("joint-angle RMS (deg)")
    for a in axs:
        a.set_xlabel("dimension r")
        a.grid(True, alpha=0.3)
        a.legend()
    fig.suptitle("reconstruction error of %s (trained on %s..%s)" % (TEST, TRAIN[0], TRAIN[-1]))
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "errors.png"))
    plt.close(fig)
    t0 = stage("plot", t0)

    # ---- six-panel comparison video
    if not args.no_video:
        err = {(m, r): p for m, r, _, p, _ in rows}
        ang = {(m, r): a for m, r, a, _, _ in rows}
        panels = [("original", None, "original"), ("pca", 2, "PCA r=2"), ("pca", 5, "PCA r=5"),
                  ("pca", 10, "PCA r=10"), ("kpca", 20, "KPCA r=20"), ("isomap", 10, "Isomap r=10")]
        Ps = [P_orig if m == "original" else full[(m, r, "P")] for m, r, _ in panels]
        if FPS != VIDEO_FPS:  # the video's frames by time, as mocaprender takes them
            Ps = [resample(P.reshape(P.shape[0], -1), FPS, VIDEO_FPS).reshape(-1, *P.shape[1:])
                  for P in Ps]
        bones = skel["bones"]
        segs = [(b.parent, i) for i, b in enumerate(bones) if b.parent >= 0]
        fig = plt.figure(figsize=(12.8, 7.2), dpi=100)
        axes, lines = [], []
        half = 0.5 * max(np.ptp(P_orig[:, :, 1]), 1.0) * 1.05    # height span, cm
        for k, (m, r, label) in enumerate(panels):
            ax = fig.add_subplot(2, 3, k + 1, projection="3d")
            ax.view_init(elev=12, azim=30)
            ax.set_box_aspect((1, 1, 1), zoom=1.3)
            ax.set_xticklabels([])
            ax.set_yticklabels([])
            ax.set_zticklabels([])
            if m == "original":
                ax.set_title(label)
            else:
                ax.set_title("%s: %.2f cm, %.2f deg" % (label, err[(m, r)], ang[(m, r)]))
            col = "k" if m == "original" else "C%d" % k
            ls = [ax.plot([], [], [], "-", color=col, lw=2)[0] for _ in segs]
            axes.append(ax)
            lines.append(ls)
        title = fig.suptitle("")
        fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.92, wspace=0.0, hspace=0.08)
        writer = FFMpegWriter(fps=VIDEO_FPS, codec="libx264",
                              extra_args=["-preset", "superfast", "-crf", "23",
                                          "-pix_fmt", "yuv420p", "-threads", "2"])
        nframes = Ps[0].shape[0]
        with writer.saving(fig, os.path.join(args.out, "comparison.mp4"), dpi=100):
            for f in range(nframes):
                c = Ps[0][f, 0]                   # camera follows the root
                for ax, ls, P in zip(axes, lines, Ps):
                    for ln, (a, b) in zip(ls, segs):
                        # mocap Y is up: plot (x, z, y)
                        ln.set_data_3d([P[f, a, 0], P[f, b, 0]], [P[f, a, 2], P[f, b, 2]],
                                       [P[f, a, 1], P[f, b, 1]])
                    ax.set_xlim(c[0] - half, c[0] + half)
                    ax.set_ylim(c[2] - half, c[2] + half)
                    ax.set_zlim(c[1] - half, c[1] + half)
                title.set_text("%s   t = %.2f s   frame %d/%d" % (TEST, f / VIDEO_FPS, f + 1,
                                                                  nframes))
                writer.grab_frame()
        plt.close(fig)
        t0 = stage("video", t0)

    # ---- report
    print("python baseline (numpy %s, scikit-learn %s, matplotlib %s; OMP/OPENBLAS threads %s/%s)"
          % (np.__version__, __import__("sklearn").__version__, matplotlib.__version__,
             os.environ.get("OMP_NUM_THREADS"), os.environ.get("OPENBLAS_NUM_THREADS")))
    print("  %d training poses, %d test poses, %d features, sigma %.4f"
          % (Xtr.shape[0], Xte.shape[0], Xtr.shape[1], sigma))
    print("  %-8s %4s %10s %10s %10s" % ("method", "r", "angle(deg)", "pos RMS", "MPJPE(cm)"))
    for meth, r, a, p, mp in rows:
        print("  %-8s %4d %10.3f %10.3f %10.3f" % (meth, r, a, p, mp))
    p10 = [p for m, r, _, p, _ in rows if m == "pca" and r == 10][0]
    print("cross-check: PCA r=10 pos_rms_cm %s = %.6f" % (TEST, p10))
    print("stage times (s):")
    for name, t in times:
        print("  %-8s %7.3f" % (name, t))
    total = time.perf_counter() - T_START
    print("total %.3f s" % total)
    return 0


if __name__ == "__main__":
    sys.exit(main())
