"""The stiffness drawn on the robot in 3D: the layers (tip frame, compliance ellipsoid,
eigenscrews, wrench, deformed arm), the robot's meshes, the GLB scene and the browser view."""
