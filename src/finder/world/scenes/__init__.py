"""Scene generation: layout, furniture, small objects, meshes, rendering and the camera walk."""
