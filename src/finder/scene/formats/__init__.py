"""Loaders for external RGB-D layouts (ScanNet, posed_images, Replica, TUM).

Importing this package registers each loader (a ``finder.scene.SceneFormat``) under ``scene_format``
(see ``finder.registry``).
All loaders give Finder's conventions (camera-to-world poses, OpenCV camera axes) but keep the
dataset's own world frame, which need not be z-up: each records a guess in
``scene.up_axis`` (and a warning when it is not ``+z``) instead of rotating the data.
"""

from finder.scene.formats import posed_images, replica, scannet, tum

__all__ = ["posed_images", "replica", "scannet", "tum"]
