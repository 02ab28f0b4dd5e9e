# Conda environment for users who prefer conda (`snakemake --sdm conda`). The pinned versions are the
# ones in requirements.txt, which `make` installs into .venv/ for everyone else.
name: exomuscle
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.txt
      - -e ..
