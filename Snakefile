# iceshear campaign: engine -> templates -> packing (size x seed) -> shear (case x size x seed)
# -> per-run tables -> aggregate -> figures -> metrics -> report.   See docs/pipeline.md.
#
#   snakemake --cores 2                                   # the campaign (config.yaml)
#   snakemake --cores 2 --configfile config/ci.yaml       # the tiny CI campaign
#   snakemake --cores 2 --configfile config/studies/<study>.yaml   # a study: its target, its rule file
#                                                         # workflow/rules/<study>.smk (docs/pipeline.md, Studies)
#   snakemake --profile profiles/slurm                    # on a SLURM cluster
#   snakemake --report results/report/snakemake.html      # Snakemake's report of a finished campaign
from snakemake.utils import min_version

min_version("8.0")

configfile: "config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/engine.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/dt_convergence.smk"
include: "workflow/rules/diagnostics.smk"
include: "workflow/rules/scaling.smk"
include: "workflow/rules/shape.smk"
include: "workflow/rules/bench.smk"


report: "workflow/report/workflow.rst"


# the default target: the files of the configuration's study (key `study`, config/studies/<study>.yaml; without
# it the campaign), as the study's rule file registered them in STUDY_TARGETS (common.smk)
rule all:
    input:
        study_target,
