"""Rule claims: evaluate the claims ledger (CSV and markdown)."""
from shockbed.pipeline import claims_ledger, logged

with logged(snakemake.log[0]):
    claims_ledger(snakemake.input.tables, snakemake.input.runs, snakemake.input.table1,
                  snakemake.params.digitised_dir, snakemake.output.csv, snakemake.output.md)
