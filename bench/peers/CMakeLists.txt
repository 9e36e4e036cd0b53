# Peers of issue #5 (OctoMap, FCL, DynamicEDT3D). Filled in by the peers work.
