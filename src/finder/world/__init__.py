"""The synthetic household world: procedural apartments rendered to RGB-D with full ground truth."""
