"""sphinx-gallery scraper for magclamp's figures (Figure objects, not pyplot's)."""

from __future__ import annotations


def figures(block, block_vars, gallery_conf, **kwargs):  # type: ignore[no-untyped-def]
    """Save every new ``matplotlib.figure.Figure`` the tutorial holds, in order."""
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import figure_rst

    seen = block_vars.setdefault("_magclamp_seen", set())
    paths = []
    for obj in list(block_vars["example_globals"].values()):
        if isinstance(obj, Figure) and id(obj) not in seen:
            seen.add(id(obj))
            path = next(block_vars["image_path_iterator"])
            obj.savefig(path, dpi=80, bbox_inches="tight")
            paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"])
