# One rule per figure (fig04_psd, ...): the figure's own script is an input, so editing one
# figure script reruns that figure only. Every script takes the manifest and writes
# <out-dir>/<name>.png, .pdf and .caption.md (docs/pipeline.md).

for _fig in config["figures"]:

    rule:
        name:
            _fig
        input:
            unpack(lambda w, _fig=_fig: figure_extra_inputs(_fig)),
            script=f"figures/{_fig}.py",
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
