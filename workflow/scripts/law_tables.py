"""Rule law_tables: thesis Tables 5.1-5.5 (CSV and Markdown) from the models' results."""

from pathlib import Path

from humanjoint.workflow.runner import logged
from humanjoint.workflow.stages.laws import write_tables

with logged(snakemake.log[0]) as log:
    models = snakemake.params.models
    files = {Path(f).name: f for f in snakemake.output}
    out = {key: (files[f"{key}.csv"], files[f"{key}.md"]) for key in snakemake.params.tables}
    tables = write_tables(models, snakemake.params.roles, dict(zip(models, snakemake.input.coefficients)),
                          dict(zip(models, snakemake.input.performance)), dict(zip(models, snakemake.input.fit)), out,
                          synthetic=snakemake.params.synthetic)
    for key, table in tables.items():
        log.info("%s\n%s", key, table.to_string(index=False))
