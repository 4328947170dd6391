# Our LIGGGHTS build (content-addressed cache; a no-op relink when nothing changed).
rule engine:
    input:
        "engine/build.sh",
        sorted(str(p) for p in Path("engine/patches").glob("*") if p.is_file()),
        sorted(str(p) for p in Path("src_contact_model").glob("*") if p.is_file()),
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
        "engine/superquadric.whitelist",
        sorted(str(p) for p in Path("engine/patches").glob("*") if p.is_file()),
        sorted(str(p) for p in Path("src_contact_model").glob("*") if p.is_file()),
        sorted(str(p) for p in Path("src_superquadric").glob("*") if p.is_file()),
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
