"""Pure scene data (no GL): meshes, materials, lights, camera, and the scene-file loader."""
