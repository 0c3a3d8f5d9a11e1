# The engine: build it if it is missing, write run configs, prepare specimens, shear them.
# Every prepare/shear passes --resume: a job killed half-way continues from its checkpoint
# (OUT.ckpt.h5, which is no declared output, so Snakemake keeps it) to the same bytes.


rule build_engine:
    # Only when the binary is missing: consumers take it as ancient(), so a rebuilt engine
    # does not rerun finished simulations (docs/workflow.md: --forcerun prepare after an
    # engine change that alters results).
    output:
        ENGINE,
    params:
        build=lambda w, output: os.path.dirname(os.path.dirname(output[0])),
    log:
        f"{P}/logs/build_engine.log",
    threads: 4  # scaled down to --cores when fewer
    shell:
        "(test -f {params.build}/build.ninja || cmake -S . -B {params.build} -G Ninja -DCMAKE_BUILD_TYPE=Release)"
        " > {log} 2>&1 && cmake --build {params.build} -j {threads} >> {log} 2>&1"


rule run_config:
    # The engine run YAML of a specimen (prepare) or a shear run, from the profile. The config
    # is a param here and its digest a param of prepare/shear, which take the file as
    # ancient(): a change of the profile reruns exactly the runs whose config it changes.
    input:
        script="workflow/scripts/make_run_config.py",
    output:
        f"{P}/configs/{{name}}.yaml",
    params:
        cfg=lambda w: json.dumps(PLAN.run_config(w.name), sort_keys=True),
        header=lambda w: f"profile {config['profile']}, {w.name}",
        py=sys.executable,
    log:
        f"{P}/logs/run_config/{{name}}.log",
    shell:
        "{params.py} {input.script} --json {params.cfg:q} --header {params.header:q} -o {output} > {log} 2>&1"


rule prepare:
    # One specimen per axial stress (and seed), shared by every group at that stress.
    input:
        engine=ancient(ENGINE),
        config=ancient(f"{P}/configs/{{state}}.yaml"),
    output:
        f"{P}/states/{{state,s[0-9.]+(_seed[0-9]+)?}}.h5",
    params:
        config_digest=lambda w: config_digest(w.state),
    log:
        f"{P}/logs/prepare/{{state}}.log",
    threads: config["threads"]["prepare"]
    resources:
        mem_mb=1000,
        runtime=240,
    shell:
        "{input.engine} prepare {input.config} -o {output} --threads {threads} --resume > {log} 2>&1"


rule prepare_validation:
    input:
        engine=ancient(ENGINE),
        config=ancient(f"{P}/configs/{{state}}.yaml"),
    output:
        f"{P}/states/{{state,validation_[^/]+}}.h5",
    params:
        config_digest=lambda w: config_digest(w.state),
    log:
        f"{P}/logs/prepare/{{state}}.log",
    threads: config["threads"]["validation"]
    resources:
        mem_mb=2000,
        runtime=720,
    shell:
        "{input.engine} prepare {input.config} -o {output} --threads {threads} --resume > {log} 2>&1"


rule shear:
    # One shear run: main matrix, rate, scaling and seed-scatter runs.
    input:
        engine=ancient(ENGINE),
        config=ancient(f"{P}/configs/{{run}}.yaml"),
        state=state_of,
    output:
        f"{P}/runs/{{run,(?!validation_)[^/]+}}.h5",
    params:
        config_digest=lambda w: config_digest(w.run),
    log:
        f"{P}/logs/shear/{{run}}.log",
    threads: config["threads"]["shear"]
    resources:
        mem_mb=2000,
        runtime=720,
    shell:
        "{input.engine} shear {input.config} --state {input.state} -o {output} --threads {threads} --resume > {log} 2>&1"


rule shear_validation:
    input:
        engine=ancient(ENGINE),
        config=ancient(f"{P}/configs/{{run}}.yaml"),
        state=state_of,
    output:
        f"{P}/runs/{{run,validation_[^/]+}}.h5",
    params:
        config_digest=lambda w: config_digest(w.run),
    log:
        f"{P}/logs/shear/{{run}}.log",
    threads: config["threads"]["validation"]
    resources:
        mem_mb=4000,
        runtime=1440,
    shell:
        "{input.engine} shear {input.config} --state {input.state} -o {output} --threads {threads} --resume > {log} 2>&1"


rule fragments:
    # Fig. 6 input: the engine's own fragment pattern of one parent.
    input:
        engine=ancient(ENGINE),
    output:
        f"{P}/fragments.json",
    params:
        d=config["fragments"]["diameter_mm"],
        seed=config["fragments"]["seed"],
        parent=config["fragments"]["parent_id"],
    log:
        f"{P}/logs/fragments.log",
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "{input.engine} fragments --diameter-mm {params.d} --seed {params.seed} --parent-id {params.parent}"
        " -o {output} > {log} 2>&1"
