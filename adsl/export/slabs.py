"""Convex pieces by halving: a fast decomposition for tubes, handles and bent bars.

A part that is neither boxes nor a lathe (a swept handle, a banana, a bent
stem) is cut in half across its longest axis until every connected piece is
nearly convex: its hull adds at most :data:`GAP` of mean thickness over the
piece's surface, and it has no through-hole (genus 0: a hull would close
it). Each cut follows the solid exactly (manifold3d's plane split), so the
pieces' hulls hug the solid; a piece that will not converge within
:data:`MAX_PIECES` leaves the part to the caller (a coarser pass, then CoACD).
"""

from __future__ import annotations

import numpy as np

__all__ = ["COARSE_MAX_PIECES", "GAP", "MAX_PIECES", "coarse_budget", "slab_pieces"]

GAP = 5e-4  # m: mean thickness a piece's hull may add to it
MAX_PIECES = 48
TRIANGLES_PER_PIECE = 8  # the coarse pass allows one piece per this many triangles...
COARSE_MAX_PIECES = 512  # ...up to this many, so MuJoCo compiles the part in well under a second


def coarse_budget(n_triangles: int) -> int:
    """Pieces allowed to the coarse pass (twice :data:`GAP`): four times :data:`MAX_PIECES`, or
    more for a finely tessellated part. Tessellation by size gives a union of lofts and wings
    more facets to follow (the plane's airframe: 2.4k triangles, 203 pieces at 1 mm)."""
    if MAX_PIECES <= 0:  # slabs are turned off
        return 0
    return min(COARSE_MAX_PIECES, max(4 * MAX_PIECES, n_triangles // TRIANGLES_PER_PIECE))


def slab_pieces(vertices: np.ndarray, faces: np.ndarray, gap: float = GAP, max_pieces: int | None = None):
    """Point sets whose hulls are the pieces, or None (not a closed solid, or more than
    ``max_pieces``, default :data:`MAX_PIECES`)."""
    max_pieces = MAX_PIECES if max_pieces is None else max_pieces
    from manifold3d import Error

    from adsl.meshes import manifold_from_mesh

    solid = manifold_from_mesh(vertices, faces)
    if solid.status() != Error.NoError or solid.is_empty():
        return None
    done: list[np.ndarray] = []
    pending = [solid]
    while pending:
        part = pending.pop()
        for piece in part.decompose():
            volume, area = piece.volume(), piece.surface_area()
            if volume <= 0:
                continue
            hull = piece.hull()
            points = np.asarray(piece.to_mesh().vert_properties, dtype=np.float64)[:, :3]
            if hull.volume() - volume <= gap * area / 2 and piece.genus() == 0:
                done.append(points)
            else:
                centre = points.mean(axis=0)
                spread = np.linalg.eigh(np.cov((points - centre).T))[1][:, -1]  # the piece's long axis
                offset = float(centre @ spread)
                a, b = piece.split_by_plane(tuple(float(x) for x in spread), offset)
                if a.is_empty() or b.is_empty():
                    return None
                pending += [a, b]
            if len(done) + len(pending) > max_pieces:
                return None
    return done or None
