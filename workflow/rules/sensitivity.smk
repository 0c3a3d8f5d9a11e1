# Sensitivity of the claims to the profile's departures (docs/sensitivity.md): each
# alternative in config/profiles/sensitivity/ shears the cells it lists with one departure
# undone, and the claims checker judges a manifest with its runs in place of the profile's
# there and the profile's runs elsewhere. Targets:
#   sensitivity              results/<profile>/sensitivity.md, every alternative run first
#   sensitivity_NAME         one alternative's claims (results/<profile>/sensitivity/NAME/claims.json)
# Like every engine rule they rerun only what is missing and pass --resume.

include: "sensitivity_common.smk"


wildcard_constraints:
    alt="[a-z][a-z0-9_]*",


rule sensitivity_run_config:
    # An alternative's engine run YAML (its own specimens and its runs).
    input:
        script="workflow/scripts/make_run_config.py",
    output:
        f"{SP}/{{alt}}/configs/{{name}}.yaml",
    params:
        cfg=lambda w: json.dumps(sens_config(w, w.name), sort_keys=True),
        header=lambda w: f"profile {config['profile']}, sensitivity {w.alt}, {w.name}",
        py=sys.executable,
    log:
        f"{SP}/{{alt}}/logs/run_config/{{name}}.log",
    shell:
        "{params.py} {input.script} --json {params.cfg:q} --header {params.header:q} -o {output} > {log} 2>&1"


rule sensitivity_prepare:
    # A specimen the profile does not prepare the same way (e.g. another contact stiffness).
    input:
        engine=ancient(ENGINE),
        config=ancient(f"{SP}/{{alt}}/configs/{{state}}.yaml"),
    output:
        f"{SP}/{{alt}}/states/{{state}}.h5",
    params:
        config_digest=lambda w: sens_digest(w, w.state),
    log:
        f"{SP}/{{alt}}/logs/prepare/{{state}}.log",
    threads: config["threads"]["prepare"]
    resources:
        mem_mb=1000,
        runtime=240,
    shell:
        "{input.engine} prepare {input.config} -o {output} --threads {threads} --resume > {log} 2>&1"


rule sensitivity_shear:
    input:
        engine=ancient(ENGINE),
        config=ancient(f"{SP}/{{alt}}/configs/{{run}}.yaml"),
        state=sens_state,
    output:
        f"{SP}/{{alt}}/runs/{{run}}.h5",
    params:
        config_digest=lambda w: sens_digest(w, w.run),
    log:
        f"{SP}/{{alt}}/logs/shear/{{run}}.log",
    threads: config["threads"]["shear"]
    resources:
        mem_mb=2000,
        runtime=1440,
    shell:
        "{input.engine} shear {input.config} --state {input.state} -o {output} --threads {threads} --resume > {log} 2>&1"


rule sensitivity_summarise:
    input:
        result=f"{SP}/{{alt}}/runs/{{run}}.h5",
        module="analysis/summarise.py",
    output:
        f"{SP}/{{alt}}/summaries/{{run}}.json",
    params:
        py=sys.executable,
    log:
        f"{SP}/{{alt}}/logs/summarise/{{run}}.log",
    resources:
        mem_mb=2000,
        runtime=15,
    shell:
        "{params.py} -m analysis.summarise {input.result} -o {output} > {log} 2>&1"


rule sensitivity_manifest:
    # The profile's matrix with the alternative's runs in place of the profile's in the cells
    # it shears, so that every claim has its whole matrix; `sensitivity` says which cells.
    input:
        unpack(sens_manifest_inputs),
        claims="config/claims.yaml",
        script="workflow/scripts/sensitivity_manifest.py",
    output:
        f"{SP}/{{alt}}/manifest.json",
    params:
        py=sys.executable,
        profile=lambda w: f"{config['profile']}/sensitivity/{w.alt}",
        description=lambda w: f"{config.get('description', '')} Sensitivity alternative {w.alt}: "
                              f"{sens(w).spec['description']}",
        rate_evidence=config.get("rate", {}).get("evidence", ""),
        runs=lambda w: json.dumps(sens(w).manifest_runs(), sort_keys=True),
        block=lambda w: json.dumps(sens(w).block(SENS_DEPS), sort_keys=True),
    log:
        f"{SP}/{{alt}}/logs/manifest.log",
    shell:
        "{params.py} {input.script} --profile {params.profile:q} --description={params.description:q}"
        " --rate-evidence={params.rate_evidence:q} --runs-json {params.runs:q}"
        " --sensitivity-json {params.block:q} --claims {input.claims} -o {output} > {log} 2>&1"


rule sensitivity_claims:
    # The claims checker on the alternative's manifest, exactly as on the profile's.
    input:
        manifest=f"{SP}/{{alt}}/manifest.json",
        modules=claims_modules(),
    output:
        json=f"{SP}/{{alt}}/claims.json",
        md=f"{SP}/{{alt}}/claims.md",
    params:
        py=sys.executable,
        out_dir=lambda w, output: os.path.dirname(output.json),
    log:
        f"{SP}/{{alt}}/logs/claims.log",
    resources:
        mem_mb=2000,
        runtime=15,
    shell:
        "{params.py} -m analysis.claims --manifest {input.manifest} --out-dir {params.out_dir} > {log} 2>&1"


rule sensitivity_table:
    # One row per claim, one column per alternative and the profile's own; every cell the
    # checker's verdict on that manifest.
    input:
        default=f"{P}/claims.json",
        alternatives=lambda w: sens_all_claims(),
        departures=SENS_DEPARTURES,
        files=[a.path for a in SENS.values()],
        script="workflow/scripts/sensitivity_table.py",
    output:
        f"{P}/sensitivity.md",
    params:
        py=sys.executable,
        profile=SENS_OF,
        # the folders, from the files they hold: ALT_DIR/NAME/claims.json, SENS_DIR/NAME.yaml
        alt_dir=lambda w, input: os.path.dirname(os.path.dirname(input.alternatives[0])),
        alternatives=lambda w, input: os.path.dirname(input.files[0]),
    log:
        f"{P}/logs/sensitivity_table.log",
    shell:
        "{params.py} {input.script} --profile {params.profile} --alternatives {params.alternatives}"
        " --departures {input.departures} --default {input.default} --alt-dir {params.alt_dir}"
        " -o {output} > {log} 2>&1"


rule sensitivity:
    # Target: the sensitivity table, every alternative run and judged first.
    input:
        f"{P}/sensitivity.md",


for _alt in SENS:

    rule:
        # Target: one alternative's runs, summaries, manifest and claims.
        name:
            f"sensitivity_{_alt}"
        input:
            f"{SP}/{_alt}/claims.json",


localrules:
    sensitivity_run_config,
    sensitivity_summarise,
    sensitivity_manifest,
    sensitivity_claims,
    sensitivity_table,
    sensitivity,


workflow.localrules(*[f"sensitivity_{a}" for a in SENS])
