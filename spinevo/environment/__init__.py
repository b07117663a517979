"""The satellite's environment: Sun, orbit, facets and solar radiation torques (to be filled by the
solar-torque work; nothing here yet)."""
