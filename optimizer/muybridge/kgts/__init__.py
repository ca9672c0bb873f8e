"""The reference Kinematic Gait Transition System (thesis chapter 10) and its inputs.

`runtime` is the reference the Rust/Godot runtime reproduces (tests/vectors/); `build` turns
the repository's data into the `KgtsData` it runs on (and `muybridge.export.library` into JSON);
`stages` and `transition` hold the Table 10.1 rule and the §10.3.1 transitional curves; `plan`
reads Table 10.2 plan files. docs/kgts-runtime.md states every numeric rule.
"""
