"""Rules plot_figNN: draw one paper figure (PNG and PDF)."""
from shockbed.pipeline import logged, make_figure

with logged(snakemake.log[0]):
    inputs = {k: list(v) for k, v in snakemake.input.items() if k not in ("code", "digitised")}
    make_figure(snakemake.params.number, inputs, snakemake.output.png,
                note=snakemake.params.note, digitised_dir=snakemake.params.digitised_dir)
