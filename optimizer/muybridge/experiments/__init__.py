"""Thesis chapter 8 experiments: motion grammars optimised by GE on the physics horse.

- `config`: optimisation configs (TOML, `data/experiments/`)
- `grammars`: template + seed curves + extensions -> the run's grammar
- `phenotype`: phenotype text -> gait motion (extension lines such as the stance warp)
- `fitness`: phenotype batches -> physics scores (thesis or graded invalid scores)
- `executors`: inline, local process pool, Ray
- `runner`: one optimisation (`muybridge optimise`), checkpointed, verified at the end
- `suite`: experiments of many variants x runs (`muybridge experiment`), summaries, reports
- `plots`: Fig. 8.3/8.7/8.8-style fitness curves, terrain traversal
"""
