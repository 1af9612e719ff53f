"""sphinx-gallery's image scraper for spinbeam's examples (named in ``docs/conf.py``).

The examples save their figures as files (spinbeam's figures use no pyplot state), so the
scraper moves every PNG or GIF an example block wrote next to the example into the gallery's
images and shows them.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Any


def png_scraper(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any]) -> str:
    from sphinx_gallery.scrapers import figure_rst

    folder = Path(block_vars["src_file"]).parent
    started = block_vars.setdefault("_spinbeam_started", time.time() - 1.0)
    images = []
    for image in sorted([*folder.glob("*.png"), *folder.glob("*.gif")]):
        if image.stat().st_mtime >= started:
            target = Path(next(block_vars["image_path_iterator"])).with_suffix(image.suffix)
            shutil.move(str(image), target)
            images.append(str(target))
    return str(figure_rst(images, gallery_conf["src_dir"]))


def _get_sg_image_scraper() -> Any:
    return png_scraper
