# Figures 2-13 of the paper. Rule plot_figNN draws {root}/figures/figNN.png (+ .pdf) from
# only the run files that figure reads (the metrics it plots are computed from them).
# Rule figNN is the named target for the production root: `snakemake -j2 fig07` builds
# figure 7 and its inputs and nothing else.
# Plotting is cheap: it stays on the submitting node under a cluster executor (localrule).
# Each figure's runs are at the model level the checkpoint `model_choice` gives it (the
# cheapest level within the tolerances, else the full model); its note and caption say so.

for _n in runs.FIGURE_NUMBERS:

    rule:
        name:
            f"plot_fig{_n:02d}"
        input:
            unpack(partial(figure_job_inputs, number=_n)),
        output:
            png=report(f"{{root}}/figures/fig{_n:02d}.png",
                       caption=f"../report/fig{_n:02d}.rst", category="Figures",
                       labels={"figure": f"{_n:02d}", "variant": "{root}"}),
            pdf=f"{{root}}/figures/fig{_n:02d}.pdf",
        log:
            f"{{root}}/logs/figures/fig{_n:02d}.log",
        benchmark:
            f"{{root}}/benchmarks/plot_fig{_n:02d}.tsv"
        params:
            number=_n,
            note=partial(figure_note_text, number=_n),
            model=partial(figure_model_text, number=_n),
            assumptions=partial(figure_assumptions, number=_n),
            digitised_dir=DIGITISED_DIR,
        threads: 1
        localrule: True
        run:
            jobs.figure(input, output, params, log)

    rule:
        name:
            f"fig{_n:02d}"
        input:
            expand("results/figures/fig{n:02d}.{ext}", n=_n, ext=("png", "pdf")),
        localrule: True
