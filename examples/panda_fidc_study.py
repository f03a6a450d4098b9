"""Sweep FIDC's a1 and Kp on a Panda with an unknown payload: a study."""

# /// script
# requires-python = ">=3.10"
# dependencies = ["finite_time_ctrl"]
# ///

from pathlib import Path

from finite_time_ctrl.study import load_study, run_study, write_outputs

study = load_study(Path(__file__).with_name("panda_fidc_study.toml"))
table = run_study(study, out="study_out")  # local processes, one per core
write_outputs(table, study, "study_out")
worst = table.groupby(["gain.a1", "gain.Kp", "plant.payload_mass"])["rms_e"]
print(worst.max().unstack("plant.payload_mass").round(4))
print("table: study_out/table.parquet, figures: study_out/figures/")
