# Claims (docs/spec.md §4) and the static index page.


rule claims:
    input:
        manifest=f"{P}/manifest.json",
        modules=claims_modules(),
    output:
        json=f"{P}/claims.json",
        md=f"{P}/claims.md",
    params:
        py=sys.executable,
        out_dir=lambda w, output: os.path.dirname(output.json),
    log:
        f"{P}/logs/claims.log",
    resources:
        mem_mb=2000,
        runtime=15,
    shell:
        "{params.py} -m analysis.claims --manifest {input.manifest} --out-dir {params.out_dir} > {log} 2>&1"


rule index:
    # results/<profile>/index.html: every figure with its caption, the claims table,
    # commit, profile, seeds; relative links only, opens from disk.
    input:
        manifest=f"{P}/manifest.json",
        figures=[f for name in config["figures"] for f in figure_outputs(name)],
        claims_json=f"{P}/claims.json",
        claims_md=f"{P}/claims.md",
        parameters=f"{P}/parameters.md",
        script="workflow/scripts/make_index.py",
    output:
        f"{P}/index.html",
    params:
        py=sys.executable,
        fig_dir=lambda w, input: os.path.dirname(input.figures[0]) if input.figures else "figures",
        names=" ".join(config["figures"]),
    log:
        f"{P}/logs/index.log",
    shell:
        "{params.py} {input.script} --manifest {input.manifest} --figures-dir {params.fig_dir} --figures {params.names}"
        " --claims-json {input.claims_json} --claims-md {input.claims_md} --parameters {input.parameters}"
        " -o {output} > {log} 2>&1"
