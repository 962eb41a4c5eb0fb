"""Assembly: parameters + part geometry -> one kinematic model (links, joints, tendons,
actuators, sites, loop closures) that every simulation exporter writes out."""
