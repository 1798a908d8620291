"""Which parts a render's ``highlight`` or ``frame`` selectors name.

Kept apart from the renderer so that a process which only needs to know the
selected parts (the server, describing a framed render) does not load it.
"""

from __future__ import annotations

from adsl.errors import DslArgumentError, DslLookupError
from adsl.scene import Scene

__all__ = ["match_parts"]


def match_parts(scene: Scene, highlight, argument: str = "highlight") -> list[str]:
    """Leaf part paths selected by ``highlight``, in scene order.

    ``highlight`` is one selector or a list of them, in the constraint
    checker's selector language (``table/leg_2``, ``table`` for everything
    under it, ``table/leg_*``, ``**/handle``). Raises ``DslLookupError`` naming
    the closest paths when a selector matches nothing; messages call the
    selectors by ``argument``.
    """
    from adsl.select import PathIndex, SelectorError

    selectors = [highlight] if isinstance(highlight, str) else list(highlight)
    if not selectors or not all(isinstance(p, str) and p.strip("/ ") for p in selectors):
        raise DslArgumentError(
            f"render_views: {argument} must be a part path or selector like 'table/leg_*', got {highlight!r}"
        )
    index = PathIndex(scene.paths, scene.label)
    chosen: set[int] = set()
    for selector in selectors:
        try:
            nodes = index.select(selector)
        except SelectorError as exc:
            shown = ", ".join(map(repr, exc.closest)) or "(the scene has no parts)"
            raise DslLookupError(
                f"render_views: {argument} {selector!r} matches no part; closest paths: {shown}"
            ) from None
        for node in nodes:
            chosen.update(node.leaves)
    return [p for i, p in enumerate(scene.paths) if i in chosen]
