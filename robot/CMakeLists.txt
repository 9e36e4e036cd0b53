# eodm::robot: robot sphere models from URDF (issue #6). Filled in by the robot work.
