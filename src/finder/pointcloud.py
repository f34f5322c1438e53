"""Point-cloud cleanup: voxel downsampling, Euclidean clustering (DBSCAN), outlier removal.

Exact and vectorised over points (N, 3) in metres; ``finder.geometry`` re-exports every public
name, so callers may keep importing them from there.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

_EMPTY3 = np.zeros((0, 3), dtype=np.float64)


def _voxel_keys(columns: Sequence[np.ndarray], voxel: float) -> list[np.ndarray]:
    """Per axis (3 x (N,) float64 holding integers) each point's voxel index relative to the
    cloud's corner, so only the cloud's extent matters. Column-wise: numpy reduces an (N, 3)
    array along axis 0 far slower than three columns. Kept in float64, where integers below
    2**53 add and multiply exactly: one conversion to int64 then does for the three."""
    keys = [np.floor(c / voxel) for c in columns]
    for k in keys:
        k -= k.min()
    return keys


def _dense_grid(n_cells: int, n_points: int) -> bool:
    """Whether a cloud of ``n_points`` whose box spans ``n_cells`` voxels is indexed on its box's
    dense grid (a count over the cells) rather than by sorting its voxel codes."""
    return n_cells <= max(1 << 12, 16 * n_points)


def _voxel_cells(
    columns: Sequence[np.ndarray], voxel: float, dense: bool | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Each point's voxel as (cell (N,) in 0..M-1, numbering the M occupied voxels in their
    (x, y, z) lexicographic order; the points in each (M,)).

    A cloud whose box spans few voxels per point (an object seen in one frame) is indexed on
    the dense grid of its box, which costs a count instead of a sort (``_dense_grid``; ``dense``
    forces either path); otherwise the voxel codes are sorted.
    """
    kx, ky, kz = _voxel_keys(columns, voxel)
    ext = [int(k.max()) + 1 for k in (kx, ky, kz)]
    n_cells = ext[0] * ext[1] * ext[2]
    if dense if dense is not None else _dense_grid(n_cells, len(kx)):
        kx *= ext[1]  # the cell (kx * ext[1] + ky) * ext[2] + kz of the box's grid, in place
        kx += ky
        kx *= ext[2]
        kx += kz
        cell = kx.astype(np.int64)
        counts = np.bincount(cell, minlength=n_cells)
        occupied = np.flatnonzero(counts)
        rank = np.empty(n_cells, dtype=np.int64)  # an occupied cell's place among the occupied
        rank[occupied] = np.arange(len(occupied))
        return rank[cell], counts[occupied]
    ix, iy, iz = (k.astype(np.int64) for k in (kx, ky, kz))
    if max(ext) <= (1 << 21):
        codes = (ix << 42) | (iy << 21) | iz
    else:  # a cloud over 2 million voxels across: fall back to row-wise unique (slower)
        codes = np.unique(np.stack([ix, iy, iz], axis=1), axis=0, return_inverse=True)[1].ravel()
    _, inv, counts = np.unique(codes, return_inverse=True, return_counts=True)
    return inv.ravel(), counts


def voxel_downsample(points: np.ndarray, voxel: float) -> np.ndarray:
    """One point per occupied voxel of edge ``voxel``: the mean of its points. (N, 3) -> (M, 3).

    Output order is deterministic (sorted by voxel index).
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return voxel_downsample_columns([points[:, k] for k in range(3)], voxel)


def voxel_downsample_columns(columns: Sequence[np.ndarray], voxel: float) -> np.ndarray:
    """``voxel_downsample`` of the points whose x, y and z are the three (N,) float64 ``columns``
    (as ``geometry.backproject_columns`` gives them), to the bit. (M, 3)."""
    if len(columns[0]) == 0:
        return _EMPTY3.copy()
    cell, counts = _voxel_cells(columns, voxel)
    out = np.empty((len(counts), 3))
    for d in range(3):  # sums accumulate in point order on either path, so results are the same bits
        out[:, d] = np.bincount(cell, weights=columns[d]) / counts
    return out


def voxel_keys(points: np.ndarray, voxel: float) -> np.ndarray:
    """(M,) sorted unique int64 codes of the voxels occupied by points (N, 3).

    Codes are absolute (comparable between clouds, for overlap ratios via ``np.intersect1d``);
    coordinates must lie within about +-1e6 voxels of the origin (+-26 km at 2.5 cm).
    """
    keys = np.floor(np.asarray(points, dtype=np.float64).reshape(-1, 3) / voxel).astype(np.int64)
    keys += 1 << 20
    return np.unique((keys[:, 0] << 42) | (keys[:, 1] << 21) | keys[:, 2])


def graph_components(n: int, i: np.ndarray, j: np.ndarray, ordered: bool = False) -> np.ndarray:
    """(n,) component id (its smallest member) of each node of the undirected graph with edges
    i[k]-j[k] (int arrays; ``ordered``: the caller knows i < j on every edge): roots hook onto
    smaller roots, then pointer jumping, until no edge joins two roots. Vectorised: a few rounds
    of array operations instead of a loop per edge."""
    parent = np.arange(n)
    lo, hi = (i, j) if ordered else (np.minimum(i, j), np.maximum(i, j))
    pl, ph = lo, hi  # every node is its own root at first
    while len(lo):
        if ordered:  # pl < ph: the first round's roots are the edge's ends
            np.minimum.at(parent, ph, pl)
            ordered = False
        else:
            np.minimum.at(parent, np.maximum(pl, ph), np.minimum(pl, ph))
        while True:  # path compression: every node points at its root
            up = parent[parent]
            if np.array_equal(up, parent):
                break
            parent = up
        pl, ph = parent[lo], parent[hi]
        cross = np.flatnonzero(pl != ph)  # edges still joining two roots (few after one round)
        lo, hi, pl, ph = lo[cross], hi[cross], pl[cross], ph[cross]
    return parent


def _neighbour_pairs(points: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every pair (i, j), i < j, of points within ``eps`` as two index arrays, and each point's
    degree: the points within ``eps`` of it, itself included."""
    # an unbalanced tree builds faster and finds the same pairs
    tree = cKDTree(points, balanced_tree=False, compact_nodes=False)
    pairs = tree.query_pairs(eps, output_type="ndarray")
    degree = np.bincount(pairs.ravel(), minlength=len(points)) + 1
    if not len(pairs):
        return np.zeros(0, np.int64), np.zeros(0, np.int64), degree
    return pairs[:, 0], pairs[:, 1], degree


def cluster_labels(points: np.ndarray, eps: float, min_points: int) -> np.ndarray:
    """DBSCAN labels (N,) int64 of points (N, 3); -1 is noise.

    A core point has at least ``min_points`` points (itself included) within ``eps``;
    core points within ``eps`` of each other share a cluster, and a border point joins
    the cluster of its lowest-indexed core neighbour. Labels are numbered by cluster
    size, largest first (ties: smallest first point index), so label 0 is the largest.
    Memory grows with the number of neighbour pairs: run it on voxel-downsampled clouds.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    n = len(points)
    labels = np.full(n, -1, dtype=np.int64)
    if n == 0:
        return labels
    i, j, degree = _neighbour_pairs(points, eps)
    core = degree >= min_points
    if not core.any():
        return labels
    if core.all():
        raw = graph_components(n, i, j, ordered=True)
    else:
        ci, cj = core[i], core[j]
        both = ci & cj
        comp = graph_components(n, i[both], j[both], ordered=True)
        raw = np.where(core, comp, -1)
        # border points: non-core with a core neighbour; take the lowest-indexed such neighbour
        one = np.flatnonzero(ci != cj)
        bi, bj, bcore = i[one], j[one], cj[one]  # bcore: j is the core end
        nearest = np.full(n, n, dtype=np.int64)
        np.minimum.at(nearest, np.where(bcore, bi, bj), np.where(bcore, bj, bi))
        border = nearest < n
        raw[border] = comp[nearest[border]]
    # renumber by size (desc), then by first occurrence, for deterministic output
    member = np.flatnonzero(raw >= 0)
    comp_of = raw[member]  # component ids are point indices: count and locate them on (n,) arrays
    counts = np.bincount(comp_of, minlength=n)
    first_pt = np.full(n, n, dtype=np.int64)
    np.minimum.at(first_pt, comp_of, member)
    ids = np.flatnonzero(counts)
    rank = np.lexsort((first_pt[ids], -counts[ids]))
    new_id = np.empty(n, dtype=np.int64)
    new_id[ids[rank]] = np.arange(len(ids))
    labels[member] = new_id[comp_of]
    return labels


def largest_cluster(points: np.ndarray, eps: float, min_points: int) -> np.ndarray:
    """Points (M, 3) of the largest DBSCAN cluster of points (N, 3); empty if all are noise."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    labels = cluster_labels(points, eps, min_points)
    return points[labels == 0]


def outlier_mask(points: np.ndarray, k: int = 16, std_ratio: float = 2.0) -> np.ndarray:
    """(N,) bool inliers of a statistical outlier test (as Open3D's ``remove_statistical_outlier``).

    A point is an outlier when its mean distance to its ``k`` nearest neighbours exceeds the
    cloud's mean of that quantity by more than ``std_ratio`` standard deviations.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    n = len(points)
    if n <= 2:
        return np.ones(n, dtype=bool)
    kk = min(k, n - 1)
    dist, _ = cKDTree(points).query(points, k=kk + 1)
    mean_d = dist[:, 1:].mean(axis=1)  # column 0 is the point itself
    return mean_d <= mean_d.mean() + std_ratio * mean_d.std()


def remove_outliers(points: np.ndarray, k: int = 16, std_ratio: float = 2.0) -> np.ndarray:
    """Points (M, 3) that pass ``outlier_mask``."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return points[outlier_mask(points, k, std_ratio)]
