"""Loaders for external RGB-D layouts (ScanNet, posed_images, Replica, TUM)."""
