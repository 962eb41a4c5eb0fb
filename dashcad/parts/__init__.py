"""Part builders: pure functions from validated parameters to manifold3d solids, each in
its part's own frame (documented per module). Nothing here writes files or prints."""
