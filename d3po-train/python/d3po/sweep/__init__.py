"""Sweeps of d3po runs on Ray: `python -m d3po.sweep SPEC.toml`.

A spec (TOML, every key in `examples/sweep_documented.toml`) expands into
cells (env × preset × `[grid]` point × variant) and runs (cell × seed). Each
run is a Ray task that calls the d3po CLI (`D3PO_CLI`, else `python -m d3po`):
`train`, then `eval` of the final model under the paper's and the authors'
protocols. Finished runs are not rerun; a failed one is reported and does not
stop the others. The table over cells goes to `OUT/results.md` and
`OUT/results.csv`, a front plot per cell to `OUT/<cell>/front_paper.svg`.

On a cluster (`--address`) the tasks' code travels with them (pickled by
value); each node needs the CLI (the d3po package, or `D3PO_CLI` valid on
every node) and OUT on storage that all nodes share.

Modules, in the order a sweep uses them: `spec` (the TOML and its
expansion), `run` (one run, what a task executes), `on_ray` (the tasks and
progress lines), `stats` and `results` (the table), `cli` (the command).
"""
