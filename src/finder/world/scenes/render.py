"""Ray-cast RGB-D rendering of the apartment with Embree (via embreex, as trimesh uses it).

The whole scene is ONE triangle mesh with per-face instance id, colour and texture code, so a
single Embree query per pixel gives depth, instance and colour together - they agree by
construction. Rays are cast through pixel centres with camera-frame direction
``((u - cx) / fx, (v - cy) / fy, 1)``; the hit parameter along that direction *is* the
z-depth along the optical axis (not the euclidean range), so backprojecting a depth pixel
with the same intrinsics returns the hit point exactly (up to the 1 mm PNG quantum).

Shading: per-face colour times a procedural texture (floor planks, tiles, wood grain,
fabric, rug stripes), lit by the room's ceiling light (Lambert, inverse-square-ish falloff,
hard shadows from one shadow ray per pixel), a weak fixed fill light and ambient; windows
and screens are partly self-lit; metal gets a highlight. Optional sensor effects: depth
noise with holes like a consumer RGB-D camera, and motion blur (colour averaged over poses
within the exposure).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from finder.world.scenes.catalog import (
    MAT_FABRIC,
    MAT_METAL,
    MAT_RUG,
    MAT_SCREEN,
    MAT_TILE,
    MAT_WINDOW,
    MAT_WOOD,
    MAT_WOOD_FLOOR,
)
from finder.world.scenes.meshes import Part

AMBIENT, KEY, FILL = 0.34, 0.95, 0.16
FILL_DIR = np.array([0.35, -0.55, 0.76]) / np.linalg.norm([0.35, -0.55, 0.76])


@dataclass
class SceneMesh:
    """The scene as flat arrays (picklable, so worker processes can rebuild the Embree scene)."""

    vertices: np.ndarray  # (V, 3) float64
    faces: np.ndarray  # (F, 3) int32
    face_id: np.ndarray  # (F,) int32 instance id, 0 = structure
    face_rgb: np.ndarray  # (F, 3) float32 in [0, 1]
    face_mat: np.ndarray  # (F,) uint8 texture code
    face_light: np.ndarray  # (F,) int16 index of the ceiling light of the face's room, -1 = none
    normals: np.ndarray  # (F, 3) float32
    lights: np.ndarray  # (R, 3) ceiling light per room


def build_scene_mesh(items: list[tuple[list[Part], int, int]], lights) -> SceneMesh:
    """One mesh from ``[(parts, instance_id, light_index), ...]`` (light index = the room's)."""
    verts, faces, ids, rgbs, mats, lidx = [], [], [], [], [], []
    n = 0
    for parts, inst, light in items:
        for p in parts:
            v = np.asarray(p.mesh.vertices, dtype=np.float64)
            f = np.asarray(p.mesh.faces, dtype=np.int64)
            verts.append(v)
            faces.append(f + n)
            n += len(v)
            ids.append(np.full(len(f), inst, dtype=np.int32))
            rgbs.append(np.tile(np.asarray(p.rgb, dtype=np.float32) / 255.0, (len(f), 1)))
            mats.append(np.full(len(f), p.mat, dtype=np.uint8))
            lidx.append(np.full(len(f), light, dtype=np.int16))
    V = np.concatenate(verts)
    F = np.concatenate(faces).astype(np.int32)
    e1, e2 = V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    nrm = np.cross(e1, e2)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
    return SceneMesh(
        V,
        F,
        np.concatenate(ids),
        np.concatenate(rgbs),
        np.concatenate(mats),
        np.concatenate(lidx),
        nrm.astype(np.float32),
        np.asarray(lights, dtype=np.float64).reshape(-1, 3),
    )


def _hash(*cells: np.ndarray) -> np.ndarray:
    """Deterministic per-cell pseudo-random values in [0, 1) (integer mixing, no RNG state)."""
    h = np.zeros(cells[0].shape, dtype=np.int64)
    for c, m in zip(cells, (73856093, 19349663, 83492791)):
        h ^= (c.astype(np.int64) * m) & 0x7FFFFFFF
    h = (h * 2654435761) & 0xFFFFFFFF
    return ((h >> 8) & 0xFFFF).astype(np.float32) / 65536.0


def texture(mat: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Brightness factor (N,) of the procedural texture of each hit (code ``mat``, point ``P``)."""
    f = np.ones(len(P), dtype=np.float32)
    x, y, z = P[:, 0], P[:, 1], P[:, 2]
    m = mat == MAT_WOOD_FLOOR
    if m.any():
        plank = np.floor(y[m] / 0.16)
        seg = np.floor((x[m] + _hash(plank) * 1.7) / 1.3)
        seam = ((y[m] / 0.16) % 1.0 < 0.04) | (((x[m] + _hash(plank) * 1.7) / 1.3) % 1.0 < 0.006)
        f[m] = (
            (0.8 + 0.28 * _hash(plank, seg))
            * (1 + 0.05 * np.sin(x[m] * 41 + 3 * np.sin(y[m] * 13)))
            * np.where(seam, 0.68, 1.0)
        )
    m = mat == MAT_TILE
    if m.any():
        u, v = x[m] / 0.3, y[m] / 0.3
        seam = (u % 1.0 < 0.035) | (v % 1.0 < 0.035)
        f[m] = np.where(seam, 0.72, 0.95 + 0.08 * _hash(np.floor(u), np.floor(v)))
    m = mat == MAT_FABRIC
    if m.any():
        f[m] = 0.93 + 0.1 * _hash(np.floor(x[m] / 0.012), np.floor(y[m] / 0.012), np.floor(z[m] / 0.012))
    m = mat == MAT_WOOD
    if m.any():
        f[m] = 1 + 0.08 * np.sin((x[m] + y[m]) * 55 + 5 * np.sin(z[m] * 8 + x[m] * 6))
    m = mat == MAT_RUG
    if m.any():
        band = np.floor((x[m] + y[m]) / 0.14) % 3
        f[m] = np.choose(band.astype(np.int64), [1.0, 0.72, 1.22]).astype(np.float32) * (
            0.95 + 0.08 * _hash(np.floor(x[m] / 0.01), np.floor(y[m] / 0.01))
        )
    return f


class Renderer:
    """Casts rays into a ``SceneMesh``; one instance per process (Embree scenes do not pickle)."""

    def __init__(self, mesh: SceneMesh):
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh

        self.mesh = mesh
        # Embree works in float32: cast relative to the scene's corner to keep precision.
        self.origin = mesh.vertices.min(axis=0)
        self.scene = rtcore_scene.EmbreeScene()
        TriangleMesh(
            scene=self.scene,
            vertices=(mesh.vertices - self.origin).astype(np.float32),
            indices=mesh.faces.astype(np.int32),
        )
        self._grids: dict = {}

    def cast(self, origins: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest hit of each ray (origins relative to ``self.origin``, float32): t (inf on a miss), face (-1)."""
        res = self.scene.run(origins, dirs, output=1)
        prim = res["primID"]
        t = res["tfar"]
        t[prim < 0] = np.inf
        return t, prim

    def occluded(self, origins: np.ndarray, dirs: np.ndarray, dist: np.ndarray) -> np.ndarray:
        hit = self.scene.run(
            np.ascontiguousarray(origins, dtype=np.float32),
            np.ascontiguousarray(dirs, dtype=np.float32),
            dists=dist.astype(np.float32),
            query="OCCLUDED",
        )
        return np.asarray(hit) >= 0

    def _grid(self, K):
        """Camera-frame ray directions (N, 3) through pixel centres, and their inverse lengths (cached)."""
        key = (K.fx, K.fy, K.cx, K.cy, K.width, K.height)
        if key not in self._grids:
            u, v = np.meshgrid(np.arange(K.width, dtype=np.float64), np.arange(K.height, dtype=np.float64))
            cam = np.stack([(u - K.cx) / K.fx, (v - K.cy) / K.fy, np.ones_like(u)], -1).reshape(-1, 3)
            self._grids[key] = (cam.astype(np.float32), (1.0 / np.linalg.norm(cam, axis=1)).astype(np.float32))
        return self._grids[key]

    def geometry(self, pose: np.ndarray, K) -> dict[str, np.ndarray]:
        """Depth (H, W) metres (0 = miss), instance ids, face index and |cos| between ray and surface."""
        cam, inv = self._grid(K)
        pose = np.asarray(pose, dtype=np.float64)
        # world directions with camera-frame z = 1; written out because a BLAS matmul on (N, 3)
        # arrays is slow here and spins threads that fight the worker processes for cores
        R = pose[:3, :3].astype(np.float32)
        d = np.empty_like(cam)
        for i in range(3):
            d[:, i] = cam[:, 0] * R[i, 0] + cam[:, 1] * R[i, 1] + R[i, 2]
        eye = (pose[:3, 3] - self.origin).astype(np.float32)
        o = np.ascontiguousarray(np.broadcast_to(eye, d.shape))
        t, prim = self.cast(o, d)
        hit = np.flatnonzero(prim >= 0)
        pf = prim[hit]
        depth = np.zeros(len(t), dtype=np.float32)
        depth[hit] = t[hit]
        inst = np.zeros(len(t), dtype=np.int32)
        inst[hit] = self.mesh.face_id[pf]
        dn = d[hit] * inv[hit, None]
        ndot = np.einsum("ij,ij->i", self.mesh.normals[pf], dn)
        cos = np.zeros(len(t), dtype=np.float32)
        cos[hit] = np.abs(ndot)
        shp = (K.height, K.width)
        return {
            "depth": depth.reshape(shp),
            "instance": inst.reshape(shp),
            "cos": cos.reshape(shp),
            "hit": hit,
            "prim": pf,
            "t": t[hit],
            "dn": dn,
            "ndot": ndot,
            "eye": eye,
            "d": d[hit],
            "n_pix": len(t),
        }

    def shade(self, g: dict[str, np.ndarray], K) -> np.ndarray:
        """(H, W, 3) uint8 colour for the hits in ``g`` (from ``geometry``)."""
        pf, dn = g["prim"], g["dn"]
        Pl = g["eye"] + g["d"] * g["t"][:, None]  # hit points, relative to self.origin (float32)
        P = Pl + self.origin.astype(np.float32)
        n = self.mesh.normals[pf] * np.where(g["ndot"] > 0, -1.0, 1.0).astype(np.float32)[:, None]  # face the viewer
        mat = self.mesh.face_mat[pf]
        base = self.mesh.face_rgb[pf] * texture(mat, P)[:, None]
        li = self.mesh.face_light[pf]
        has = li >= 0
        lights = self.mesh.lights.astype(np.float32) if len(self.mesh.lights) else np.zeros((1, 3), np.float32)
        Ld = lights[np.maximum(li, 0)] - P
        dist = np.maximum(np.sqrt(np.einsum("ij,ij->i", Ld, Ld)), 1e-6)
        lam = np.clip(np.einsum("ij,ij->i", n, Ld) / dist, 0, None) * has
        lit = np.flatnonzero(lam > 0)
        if len(lit):  # hard shadows: is the ceiling light visible from the hit point?
            blocked = self.occluded(Pl[lit] + n[lit] * 2e-3, Ld[lit], np.full(len(lit), 0.995))
            lam[lit[blocked]] = 0.0
        fall = 1.0 / (1.0 + 0.09 * dist**2)
        inten = (
            AMBIENT
            + KEY * lam * fall
            + FILL * np.clip(n[:, 0] * FILL_DIR[0] + n[:, 1] * FILL_DIR[1] + n[:, 2] * FILL_DIR[2], 0, None)
            + 0.08 * np.abs(g["ndot"])
        )
        col = base * inten[:, None]
        m = mat == MAT_METAL
        if m.any():  # a highlight from the ceiling light
            r = dn[m] - 2 * np.einsum("ij,ij->i", dn[m], n[m])[:, None] * n[m]
            spec = np.clip(np.einsum("ij,ij->i", r, Ld[m]) / dist[m], 0, None) ** 24 * (lam[m] > 0)
            col[m] += 0.45 * spec[:, None]
        m = mat == MAT_SCREEN
        col[m] = base[m] * (0.7 + 0.3 * inten[m, None]) + 0.05 * np.clip((P[m, 2] % 1.0), 0, 1)[:, None]
        m = mat == MAT_WINDOW  # daylight: self-lit, brighter towards the top
        col[m] = base[m] * (1.0 + 0.12 * ((P[m, 2] % 3.0) - 1.5))[:, None]
        out = np.zeros((g["n_pix"], 3), dtype=np.uint8)
        out[g["hit"]] = np.clip(col * 255.0 + 0.5, 0, 255).astype(np.uint8)
        return out.reshape(K.height, K.width, 3)

    def render(self, pose: np.ndarray, K, subposes=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(rgb, depth, instance, cos) for a camera-to-world ``pose``; colour averaged over ``subposes``."""
        g = self.geometry(pose, K)
        if subposes:
            acc = np.zeros((K.height, K.width, 3), dtype=np.float32)
            for sp in subposes:
                acc += self.shade(self.geometry(sp, K), K)
            rgb = np.clip(acc / len(subposes) + 0.5, 0, 255).astype(np.uint8)
        else:
            rgb = self.shade(g, K)
        return rgb, g["depth"], g["instance"], g["cos"]


def sensor_depth(depth: np.ndarray, cos: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Consumer-sensor depth: range-dependent noise, range limits, holes at grazing angles and edges.

    Axial noise follows the Kinect model of Nguyen et al. (2012), sigma = 1.2 mm + 1.9 mm (z-0.4)^2.
    """
    z = depth.astype(np.float64)
    valid = z > 0
    sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2
    out = z + rng.normal(0.0, 1.0, z.shape) * sigma
    holes = ~valid | (z < 0.25) | (z > 8.0)
    holes |= (cos < 0.12) & (rng.uniform(size=z.shape) < 0.8)
    jump = np.zeros_like(valid)
    dz = np.abs(np.diff(z, axis=1)) > 0.04 * np.maximum(z[:, 1:], 0.1)
    jump[:, 1:] |= dz
    jump[:, :-1] |= dz
    dz = np.abs(np.diff(z, axis=0)) > 0.04 * np.maximum(z[1:], 0.1)
    jump[1:] |= dz
    jump[:-1] |= dz
    holes |= jump & (rng.uniform(size=z.shape) < 0.6)
    holes |= rng.uniform(size=z.shape) < 0.003
    out[holes] = 0.0
    return out.astype(np.float32)
