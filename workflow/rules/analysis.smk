# Per-run analysis, the manifest, VTK export and the parameters table.


rule summarise:
    input:
        result=f"{P}/runs/{{run}}.h5",
        module="analysis/summarise.py",
    output:
        f"{P}/summaries/{{run}}.json",
    params:
        py=sys.executable,
    log:
        f"{P}/logs/summarise/{{run}}.log",
    resources:
        mem_mb=2000,
        runtime=15,
    shell:
        "{params.py} -m analysis.summarise {input.result} -o {output} > {log} 2>&1"


rule manifest:
    # The single input of every figure script, the claims checker and the index
    # (docs/pipeline.md). The commit is read when the manifest is written, not a param:
    # a new commit alone does not rerun the figures.
    input:
        results=simulation_results(),
        summaries=simulation_summaries(),
        claims="config/claims.yaml",
        script="workflow/scripts/make_manifest.py",
    output:
        f"{P}/manifest.json",
    params:
        py=sys.executable,
        profile=config["profile"],
        runs=json.dumps(PLAN.manifest_runs(), sort_keys=True),
        description=config.get("description", ""),
        rate_evidence=config.get("rate", {}).get("evidence", ""),
    log:
        f"{P}/logs/manifest.log",
    shell:
        # --key=value: an empty value (no description, no rate evidence) stays one argument.
        "{params.py} {input.script} --profile {params.profile} --description={params.description:q}"
        " --rate-evidence={params.rate_evidence:q}"
        " --runs-json {params.runs:q} --claims {input.claims} -o {output} > {log} 2>&1"


rule vtk:
    # ParaView export of one run's particle snapshots.
    input:
        result=f"{P}/runs/{{run}}.h5",
        module="analysis/vtk.py",
    output:
        directory(f"{P}/vtk/{{run}}"),
    params:
        py=sys.executable,
    log:
        f"{P}/logs/vtk/{{run}}.log",
    resources:
        mem_mb=2000,
        runtime=15,
    shell:
        "{params.py} -m analysis.vtk {input.result} --out-dir {output} > {log} 2>&1"


rule parameters:
    # Every engine parameter of every run, from the resolved configs in the result files
    # (root attribute `config`), with units and sources from docs/shear.md.
    input:
        results=simulation_results(),
        docs="docs/shear.md",
        script="workflow/scripts/make_parameters.py",
    output:
        f"{P}/parameters.md",
    params:
        py=sys.executable,
        profile=config["profile"],
        runs=json.dumps(PLAN.manifest_runs(), sort_keys=True),
    log:
        f"{P}/logs/parameters.log",
    shell:
        "{params.py} {input.script} --profile {params.profile} --runs-json {params.runs:q} --docs {input.docs}"
        " -o {output} > {log} 2>&1"



rule protocol_table:
    # The seed-ensemble table of a protocol study (config/profiles/study_*.yaml,
    # docs/protocol.md): mean, sd and standard error over the seeds of every measure.
    input:
        summaries=protocol_summaries,
        module="analysis/protocol.py",
    output:
        csv=f"{P}/protocol/{{table}}.csv",
        md=f"{P}/protocol/{{table}}.md",
        curves=f"{P}/protocol/{{table}}_curves.csv",
    wildcard_constraints:
        table="[a-z][a-z0-9]*",
    params:
        py=sys.executable,
        title=lambda w: f"{config['profile']}: {w.table}",
    log:
        f"{P}/logs/protocol/{{table}}.log",
    shell:
        "{params.py} -m analysis.protocol table {input.summaries} -o {output.csv} --md {output.md}"
        " --curves {output.curves} --title {params.title:q} > {log} 2>&1"


rule protocol_compare:
    # The ensemble test between two tables of the study (`compare` in the profile).
    input:
        a=f"{P}/protocol/{{a}}.csv",
        b=f"{P}/protocol/{{b}}.csv",
        module="analysis/protocol.py",
    output:
        f"{P}/protocol/{{b}}_vs_{{a}}.md",
    wildcard_constraints:
        a="[a-z][a-z0-9]*",
        b="[a-z][a-z0-9]*",
    params:
        py=sys.executable,
    log:
        f"{P}/logs/protocol/{{b}}_vs_{{a}}.log",
    shell:
        "{params.py} -m analysis.protocol compare {input.a} {input.b} --names {wildcards.a} {wildcards.b}"
        " -o {output} > {log} 2>&1"


rule protocol_plot:
    # The plot of one comparison: both tables' mean curves with ±2 se bands.
    input:
        a=f"{P}/protocol/{{a}}_curves.csv",
        b=f"{P}/protocol/{{b}}_curves.csv",
        script="figures/protocol_plot.py",
    output:
        png=f"{P}/protocol/{{b}}_vs_{{a}}.png",
        pdf=f"{P}/protocol/{{b}}_vs_{{a}}.pdf",
    wildcard_constraints:
        a="[a-z][a-z0-9]*",
        b="[a-z][a-z0-9]*",
    params:
        py=sys.executable,
    log:
        f"{P}/logs/protocol/{{b}}_vs_{{a}}_plot.log",
    shell:
        "{params.py} {input.script} {input.a} {input.b} --names {wildcards.a} {wildcards.b}"
        " -o {output.png} > {log} 2>&1"


rule protocol_plot_study:
    # The plot of a comparison with another study's table (protocol_compare_study).
    input:
        a=protocol_study_file("_curves.csv"),
        b=f"{P}/protocol/{{b}}_curves.csv",
        script="figures/protocol_plot.py",
    output:
        png=f"{P}/protocol/{{b}}_vs_{{other}}.{{a}}.png",
        pdf=f"{P}/protocol/{{b}}_vs_{{other}}.{{a}}.pdf",
    wildcard_constraints:
        other="[a-z][a-z0-9_]*",
        a="[a-z][a-z0-9]*",
        b="[a-z][a-z0-9]*",
    params:
        py=sys.executable,
    log:
        f"{P}/logs/protocol/{{b}}_vs_{{other}}.{{a}}_plot.log",
    shell:
        "{params.py} {input.script} {input.a} {input.b} --names {wildcards.other}/{wildcards.a} {wildcards.b}"
        " -o {output.png} > {log} 2>&1"


rule protocol_compare_study:
    # The ensemble test of a table against another study's table (`compare: [[OTHER/TABLE, B]]`
    # in the profile): the other study's own result if this machine has it, else the copy
    # committed in docs/protocol/OTHER/ when it finished (protocol_study_table).
    input:
        a=protocol_study_file(".csv"),
        b=f"{P}/protocol/{{b}}.csv",
        module="analysis/protocol.py",
    output:
        f"{P}/protocol/{{b}}_vs_{{other}}.{{a}}.md",
    wildcard_constraints:
        other="[a-z][a-z0-9_]*",
        a="[a-z][a-z0-9]*",
        b="[a-z][a-z0-9]*",
    params:
        py=sys.executable,
    log:
        f"{P}/logs/protocol/{{b}}_vs_{{other}}.{{a}}.log",
    shell:
        "{params.py} -m analysis.protocol compare {input.a} {input.b}"
        " --names {wildcards.other}/{wildcards.a} {wildcards.b} -o {output} > {log} 2>&1"


rule protocol_series:
    # One figure of several tables' mean curves in the order the profile's `series` lists them
    # (e.g. growth durations).
    input:
        tables=lambda w: [f"{P}/protocol/{t}_curves.csv" for t in protocol_series_tables(w.name)],
        script="figures/protocol_plot.py",
    output:
        png=f"{P}/protocol/series_{{name}}.png",
        pdf=f"{P}/protocol/series_{{name}}.pdf",
    wildcard_constraints:
        name="[a-z][a-z0-9]*",
    params:
        py=sys.executable,
        names=lambda w: protocol_series_labels(w.name),
    log:
        f"{P}/logs/protocol/series_{{name}}.log",
    shell:
        "{params.py} {input.script} {input.tables} --names {params.names} -o {output.png} > {log} 2>&1"


rule protocol_trend:
    # One figure of measures against a study parameter over finished tables (`trends` in the
    # profile), with the table of its points and the file each came from.
    input:
        tables=lambda w: protocol_trend_files(w.name),
        script="figures/protocol_trend.py",
    output:
        png=f"{P}/protocol/trend_{{name}}.png",
        pdf=f"{P}/protocol/trend_{{name}}.pdf",
        md=f"{P}/protocol/trend_{{name}}.md",
    wildcard_constraints:
        name="[a-z][a-z0-9]*",
    params:
        py=sys.executable,
        spec=lambda w: shlex.quote(json.dumps(protocol_trend_spec(w.name))),
        title=lambda w: shlex.quote(f"{config['profile']}: trend {w.name}"),
    log:
        f"{P}/logs/protocol/trend_{{name}}.log",
    shell:
        "{params.py} {input.script} --spec {params.spec} --title {params.title} -o {output.png} --md {output.md} > {log} 2>&1"


rule trends:
    # Target: every trend of the profile. Apart from `protocol`, since a trend reads finished
    # tables, another study's (or this one's, as PROFILE/TABLE) committed copy where this
    # machine has no result of its own.
    input:
        protocol_trend_outputs(),


rule protocol:
    # Target of a protocol study profile: every table, comparison and series.
    input:
        protocol_outputs(),
