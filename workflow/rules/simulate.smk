# Block templates, packings (size x seed) and shear runs (case x size x seed).
# pack and shear declare only a marker complete.json: the run folder (checkpoints included) is managed
# by analysis.setup.jobs.run_deck, so Snakemake never deletes the checkpoints of a killed run.


rule templates:
    input:
        "tools/make_templates.py",
        "analysis/setup/templates.py",
        "analysis/setup/geometry.py",
    output:
        tin=f"{RES}/templates/{{size}}/templates.in",
        info=f"{RES}/templates/{{size}}/info.in",
    params:
        py=PY,
        n=lambda wc: config["block_sizes"][wc.size]["resolution"],
        ratio=lambda wc: config["block_sizes"][wc.size]["ratio"],
        width=lambda wc: config["block_sizes"][wc.size]["width"],
        height=lambda wc: config["block_sizes"][wc.size]["height"],
        orientations=lambda wc: block_orientations(config, wc.size),
        layout=lambda wc: block_layout(config, wc.size)["layout"],
        corner_radius=lambda wc: block_layout(config, wc.size)["corner_radius"],
        block_model=lambda wc: block_model(config, wc.size),
        blockiness=lambda wc: f"{block_blockiness(config, wc.size):g}",
        density=config["material"]["density"],
        thickness=config["box"]["thickness"],
        out=lambda wc, output: str(Path(output.tin).parent),
    log:
        f"{RES}/logs/templates/{{size}}.log",
    resources:
        runtime=res("templates", "runtime"),
        mem_mb=res("templates", "mem_mb"),
    shell:
        "{params.py} -m analysis.cli templates --size {wildcards.size} --n {params.n} --ratio {params.ratio} "
        "--width {params.width} --height {params.height} --density {params.density} "
        "--orientations {params.orientations} --thickness {params.thickness} --layout {params.layout} "
        "--corner-radius {params.corner_radius} --block-model {params.block_model} --blockiness {params.blockiness} "
        "--out {params.out} > {log} 2>&1"


rule pack:
    input:
        engine=engine_for,
        deck="inputs/pack.in",
        lib=sorted(str(p) for p in Path("inputs/lib").glob("*.in")),
        tin=f"{RES}/templates/{{size}}/templates.in",
    output:
        f"{RES}/pack/{{size}}/seed{{seed}}/complete.json",
    params:
        py=PY,
        rundir=lambda wc, output: str(Path(output[0]).parent),
        vars=lambda wc, input: json.dumps(pack_vars(config, wc.size, int(wc.seed), str(Path(input.tin).parent))),
    log:
        f"{RES}/logs/pack/{{size}}/seed{{seed}}.log",
    benchmark:
        f"{RES}/benchmarks/pack/{{size}}/seed{{seed}}.tsv"
    priority: job_priority
    resources:
        runtime=res("pack", "runtime"),
        mem_mb=res("pack", "mem_mb"),
    shell:
        "{params.py} -m analysis.cli run --engine {input.engine} --deck {input.deck} --rundir {params.rundir} "
        "--vars {params.vars:q} --marker {output} --dir-var pack_dir "
        "--expect pack.restart pack_info.csv > {log} 2>&1"


rule shear:
    input:
        engine=engine_for,
        deck="inputs/shear.in",
        lib=sorted(str(p) for p in Path("inputs/lib").glob("*.in")),
        pack=f"{RES}/pack/{{size}}/seed{{seed}}/complete.json",
        tin=f"{RES}/templates/{{size}}/templates.in",
    output:
        f"{RES}/shear/{RUN}/complete.json",
    params:
        py=PY,
        rundir=lambda wc, output: str(Path(output[0]).parent),
        vars=lambda wc, input: json.dumps(shear_vars(config, wc.case, wc.size, int(wc.seed),
                                                     str(Path(input.tin).parent), str(Path(input.pack).parent))),
        expect="timeseries.csv DONE" + (" histogram.csv histogram_pairs.csv" if config["engine"]["energy"] else ""),
    log:
        f"{RES}/logs/shear/{RUN}.log",
    benchmark:
        f"{RES}/benchmarks/shear/{RUN}.tsv"
    priority: job_priority
    resources:
        runtime=res("shear", "runtime"),
        mem_mb=res("shear", "mem_mb"),
    shell:
        "{params.py} -m analysis.cli run --engine {input.engine} --deck {input.deck} --rundir {params.rundir} "
        "--vars {params.vars:q} --marker {output} --dir-var run_dir "
        "--expect {params.expect} > {log} 2>&1"
