# Your own recordings, without editing the package: the README's "Your own recordings" walk-through, worked on
# one of the public recordings (motion/bioptim_exo_wu_adl under data_root: Martin's static trial and his elbow
# flexion-extension). Merged over config/config.yaml by Snakemake:
#   mkdir -p /tmp/my_lab && cp resources/markersets/wu_bioptim.yaml /tmp/my_lab/martin_markers.yaml
#   .venv/bin/snakemake kinematics --cores 2 --configfile config/own_recordings_example.yaml
# (the target before --configfile, which takes every value after it as a config file)
# For a lab's own data: data_root is the lab's folder, the recording files are relative to it, and the marker set
# is a file beside them (`markerset: markersets/our_arm.yaml`, relative to data_root) or any absolute path.
# Every key is documented in config/schema.yaml and config/README.md.
study: own_example          # results under results/*/own_example/
data_root: ../shared        # where the recordings are read (relative to the repository, or absolute); never written

tasks: [efe]                # only the tasks you recorded: efe, es, zc, ar

recordings:
  source: files
  lab_up_axis: z            # the laboratory's vertical axis in the marker coordinates (Vicon: z)
  files:
    subjects:
      martin:
        sex: male           # selects de Leva's table for the segment masses and inertias
        mass_kg: 75.0       # no anthropometrics published for Martin: a 50th-percentile male, as config/public_data.yaml
        height_m: 1.75
        # The marker set: a committed one's stem (wu_bioptim) would do here; this names a copy of it by absolute
        # path, as a lab names its own (a path ending in .yaml or .yml, relative to data_root or absolute).
        markerset: /tmp/my_lab/martin_markers.yaml
        static: {file: motion/bioptim_exo_wu_adl/martin_statique.c3d, window_s: [0.0, 2.2]}
        # functional: {file: ..., window_s: [t0, t1]}   # range-of-motion trial for SCoRE/SARA (see the README)
    tasks:
      efe: {subject: martin, file: motion/bioptim_exo_wu_adl/martin_dynamique.c3d, window_s: [2.45, 5.15]}

kinematics:
  calibration:
    glenohumeral_centre: model   # no functional trial: the scaled model's centre and elbow axis
    elbow_axis: model
