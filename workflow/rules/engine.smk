# Our LIGGGHTS build (content-addressed cache; a no-op relink when nothing changed).
# The inputs are every file engine/build.sh hashes into its key (tests/test_engine_rule_inputs.py),
# folders recursively (engine_tree, common.smk: src_superquadric/patches/), so an edit never leaves a
# stale binary.
rule engine:
    input:
        "engine/build.sh",
        "engine/user.whitelist",
        engine_tree("engine/patches"),
        engine_tree("src_contact_model"),
    output:
        ENGINE,
    log:
        f"{RES}/logs/engine.log",
    resources:
        runtime=res("engine", "runtime"),
        mem_mb=res("engine", "mem_mb"),
    threads: 8                 # Snakemake caps it at --cores (the build uses what it gets)
    shell:
        "JOBS={threads} bash engine/build.sh > {log} 2>&1"


# The superquadric build (docs/superquadric.md): the same sources with the superquadric flags and
# src_superquadric/, for block sizes with block_model superquadric. Its own cache key and work tree.
rule engine_superquadric:
    input:
        "engine/build.sh",
        "engine/user.whitelist",
        "engine/superquadric.whitelist",
        engine_tree("engine/patches"),
        engine_tree("src_contact_model"),
        engine_tree("src_superquadric"),
    output:
        ENGINE_SQ,
    log:
        f"{RES}/logs/engine_superquadric.log",
    resources:
        runtime=res("engine", "runtime"),
        mem_mb=res("engine", "mem_mb"),
    threads: 8
    shell:
        "JOBS={threads} bash engine/build.sh superquadric > {log} 2>&1"
