"""Textured parts in the renderer: one style per picture, drawn with pyrender's base-colour texture.

A part with pictures (:mod:`adsl.textures`) is shared out into a plain piece,
drawn like any part (merged with the other opaque ones), and one piece per
picture, each its own node with ``TEXCOORD_0`` and a ``baseColorTexture``.
The picture is laid over the part's colour first, so a label's transparent
background shows the can under it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from adsl.materials import MATERIALS
from adsl.scene import Part
from adsl.shading import corner_normals
from adsl.textures import picture_over, textured_pieces, wrap_modes

__all__ = ["split_textured", "textured_node", "sharing_key"]


def split_textured(part: Part, style):
    """``style`` (a :class:`~adsl.render._scene.PartStyle` of ``part``) as one
    style per piece: the uncovered part first, then a textured style per picture."""
    closed = _closed_outward(part)
    part_normals = corner_normals(part.vertices, part.faces, seams=part.kind == "boolean")
    (corners, normals), pieces = textured_pieces(part.vertices, part.faces, part.textures, part_normals)

    def piece(c, n, **extra):
        return dataclasses.replace(
            style,
            vertices=c.reshape(-1, 3),
            faces=np.arange(3 * len(c)).reshape(-1, 3),
            normals=n,
            double_sided=not closed,
            **extra,
        )

    out = [piece(corners, normals)] if len(corners) else []
    for k, (texture, c, n, uv) in enumerate(pieces):
        look = style.look if texture.material is None else preset_look(texture.material)
        out.append(piece(c, n, texture=texture, uv=uv, path=f"{style.path}#picture{k}", look=look))
    return out


def preset_look(name: str) -> tuple:
    """(metalness, roughness, emissive or None) of a material preset, as PartStyle.look."""
    preset = MATERIALS[name]
    return preset.metalness, preset.roughness, preset.emissive if any(preset.emissive) else None


def _closed_outward(part: Part) -> bool:
    tri = part.vertices[part.faces]
    return bool(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() > 0)


def sharing_key(style) -> tuple:
    """Textured styles with equal keys can share one node: one picture over one
    colour, one finish, one culling mode (the crates of a shop in one wood)."""
    return (
        id(style.texture.picture),
        tuple(style.rgb),
        wrap_modes(style.texture),
        style.look,
        bool(style.double_sided),
    )


def textured_node(pyrender, styles, studio_gain=None):
    """One pyrender node for textured styles that share a picture (:func:`sharing_key`),
    placed at their centre (translucent nodes are sorted by position; a translucent
    style comes alone). ``studio_gain(normals, roughness)`` gives a metal's baked
    reflection, as for untextured parts."""
    styles = [styles] if not isinstance(styles, (list, tuple)) else list(styles)
    style = styles[0]
    vertices = np.concatenate([s.vertices for s in styles])
    center = (vertices.min(axis=0) + vertices.max(axis=0)) / 2.0
    positions = (vertices - center).astype(np.float32)
    normals = np.concatenate([np.asarray(s.normals, dtype=np.float32).reshape(-1, 3) for s in styles])
    # v up: pyrender flips the image rows on upload, as GL wants
    texcoords = np.concatenate([np.asarray(s.uv, dtype=np.float32).reshape(-1, 2) for s in styles])
    colors = np.tile(np.float32([1.0, 1.0, 1.0, style.alpha]), (len(positions), 1))
    metalness, roughness, emissive = style.look
    if metalness > 0 and studio_gain is not None:
        gain = 1.0 + metalness * (studio_gain(normals, roughness) - 1.0)
        colors[:, :3] = np.minimum(colors[:, :3] * gain[:, None], 1.0)
    wrap_s, wrap_t = wrap_modes(style.texture)
    rgb = picture_over(style.texture, style.rgb)
    opaque = np.concatenate([rgb, np.full((*rgb.shape[:2], 1), 255, np.uint8)], axis=2)
    texture = pyrender.Texture(  # RGBA: 4-byte texels keep every row aligned for GL, whatever the width
        source=opaque,
        source_channels="RGBA",
        sampler=pyrender.Sampler(wrapS=wrap_s, wrapT=wrap_t),
    )
    translucent = style.alpha < 1.0
    material = pyrender.MetallicRoughnessMaterial(
        baseColorFactor=[1.0, 1.0, 1.0, 1.0],
        baseColorTexture=texture,
        metallicFactor=metalness,
        roughnessFactor=roughness,
        alphaMode="BLEND" if translucent else "OPAQUE",
        doubleSided=bool(style.double_sided),
        emissiveFactor=None if emissive is None else [float(e) for e in emissive],
    )
    primitive = pyrender.Primitive(
        positions=positions,
        normals=normals,
        texcoord_0=texcoords,
        color_0=colors,
        material=material,
        mode=pyrender.constants.GLTF.TRIANGLES,
    )
    pose = np.eye(4)
    pose[:3, 3] = center
    return pyrender.Node(name=style.path, mesh=pyrender.Mesh([primitive], name=style.path), matrix=pose)
