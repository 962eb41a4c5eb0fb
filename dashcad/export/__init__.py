"""Writers: STL, 3MF, preview, URDF, MJCF, collision meshes, manifest."""
