# The reduced method comparison CI runs after the default build (.ci/run):
#
#   snakemake --cores 2 results/laws/comparison.csv --configfile config/config.yaml config/examples/comparison_ci.yaml
#
# (the target before --configfile, which takes every name after it as a file), one model, three
# methods: a few minutes. The full comparison is docs/methods/chapter5.md.
laws:
  comparison:
    models: [model1]
    methods: ["forward:cv", "stepwise", "frols:cv"]
