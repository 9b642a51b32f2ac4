#!/usr/bin/python3
"""One scikit-learn job of the scale benchmark (bench/scale_big.sh).

    /usr/bin/python3 bench/scale_sklearn.py METHOD DIR [K]

METHOD: pca, kpca or isomap; DIR holds train.npy and test.npy as
mocaprender writes them with MR_DEBUG_MATRICES (shape (d, n), transposed
here to n x d); K: Isomap's n_neighbors (the k mocaprender's run used).
r = 10 everywhere. The jobs, as in bench/baseline.py:

  pca     PCA(n_components=10, svd_solver="full"), transform, then
          inverse_transform of the test poses;
  kpca    KernelPCA(rbf, gamma = 1/(2 sigma^2), fit_inverse_transform=True,
          eigen_solver="randomized": the fastest solver scikit-learn offers
          for 10 components), sigma = the median pairwise distance of 2,000
          training poses drawn with a fixed seed (what mocaprender's
          landmark fit takes); transform + inverse_transform (the learned
          pre-image, kernel ridge regression) of the test poses;
  isomap  Isomap(n_neighbors=K, n_components=10), transform of the test
          poses and the barycentric pre-image of baseline.py (the 10 nearest
          training embeddings, LLE weights regularised by 1e-3 x trace).

The process's address space is capped at $MR_SKLEARN_GB gigabytes (default
8, the benchmark's memory budget on a shared 24 GB machine), so a job that
needs more fails with MemoryError instead of swapping the machine. Prints
one line: `sklearn METHOD n N fit F recon R rss MB` (seconds, peak RSS in
MB) or `sklearn METHOD n N failed: REASON`. Threads: OPENBLAS_NUM_THREADS
and OMP_NUM_THREADS default to 2.
"""
import os
import resource
import sys
import time

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "2")
_gb = float(os.environ.get("MR_SKLEARN_GB", "8"))
resource.setrlimit(resource.RLIMIT_AS, (int(_gb * 1e9), int(_gb * 1e9)))

import numpy as np  # noqa: E402
from scipy.spatial.distance import pdist  # noqa: E402
from sklearn.decomposition import PCA, KernelPCA  # noqa: E402
from sklearn.manifold import Isomap  # noqa: E402
from sklearn.neighbors import NearestNeighbors  # noqa: E402


def barycentric(Ytr, Yte, Xtr, k=10):
    _, idx = NearestNeighbors(n_neighbors=k).fit(Ytr).kneighbors(Yte)
    D = Yte[:, None, :] - Ytr[idx]                      # q x k x r
    G = D @ D.transpose(0, 2, 1)
    tr = np.trace(G, axis1=1, axis2=2)
    G += np.where(tr > 0, 1e-3 * tr, 1.0)[:, None, None] * np.eye(k)
    w = np.linalg.solve(G, np.ones((G.shape[0], k, 1)))[:, :, 0]
    w /= w.sum(axis=1, keepdims=True)
    return np.einsum("qk,qkd->qd", w, Xtr[idx])


def main():
    meth, d = sys.argv[1], sys.argv[2]
    k = int(sys.argv[3]) if len(sys.argv) > 3 else 10
    Xtr = np.ascontiguousarray(np.load(os.path.join(d, "train.npy")).T)
    Xte = np.ascontiguousarray(np.load(os.path.join(d, "test.npy")).T)
    n = Xtr.shape[0]
    try:
        t0 = time.perf_counter()
        if meth == "pca":
            model = PCA(n_components=10, svd_solver="full").fit(Xtr)
            t1 = time.perf_counter()
            Xh = model.inverse_transform(model.transform(Xte))
        elif meth == "kpca":
            rng = np.random.default_rng(1)
            sub = Xtr[rng.choice(n, min(n, 2000), replace=False)]
            sigma = float(np.median(pdist(sub)))
            model = KernelPCA(n_components=10, kernel="rbf", gamma=1.0 / (2.0 * sigma * sigma),
                              fit_inverse_transform=True, eigen_solver="randomized",
                              random_state=0).fit(Xtr)
            t1 = time.perf_counter()
            Xh = model.inverse_transform(model.transform(Xte))
        else:
            model = Isomap(n_neighbors=k, n_components=10).fit(Xtr)
            t1 = time.perf_counter()
            Xh = barycentric(model.embedding_, model.transform(Xte), Xtr)
        t2 = time.perf_counter()
    except MemoryError:
        print(f"sklearn {meth} n {n} failed: MemoryError (address space capped at {_gb:g} GB)")
        return 0
    assert Xh.shape == Xte.shape
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"sklearn {meth} n {n} fit {t1 - t0:.3f} recon {t2 - t1:.3f} rss {rss:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
