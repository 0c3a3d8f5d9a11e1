# One rule per figure (fig04_psd, ...): the figure's own script is an input, so editing one
# figure script reruns that figure only. Every script takes the manifest and writes
# <out-dir>/<name>.png, .pdf and .caption.md (docs/pipeline.md). A figure drawn by another
# figure's body (Fig. 12 by Fig. 10's, Fig. 14 by Fig. 13's) has that script as an input too.

FIGURE_BODIES = {"fig12_height_change": "fig10_shear_stress", "fig14_rose_horizontal": "fig13_rose_vertical"}

for _fig in config["figures"]:

    rule:
        name:
            _fig
        input:
            unpack(lambda w, _fig=_fig: figure_extra_inputs(_fig)),
            script=f"figures/{_fig}.py",
            body=f"figures/{FIGURE_BODIES.get(_fig, _fig)}.py",
            manifest=f"{P}/manifest.json",
        output:
            png=f"{FIG_DIR}/{_fig}.png",
            pdf=f"{FIG_DIR}/{_fig}.pdf",
            caption=f"{FIG_DIR}/{_fig}.caption.md",
        params:
            py=sys.executable,
            out_dir=lambda w, output: os.path.dirname(output.png),
            extra=figure_extra_args,
        log:
            f"{P}/logs/figures/{_fig}.log",
        resources:
            mem_mb=2000,
            runtime=15,
        shell:
            "{params.py} {input.script} --manifest {input.manifest} --out-dir {params.out_dir} {params.extra} > {log} 2>&1"
