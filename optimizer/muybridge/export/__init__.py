"""Exports: the versioned JSON gait library (Godot, the Rust runtime) and OpenUSD."""
