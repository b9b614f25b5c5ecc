# Conda environment for `snakemake --use-conda` (the default set-up is a venv:
# `pip install -r environment.txt`, which CI tests; this file mirrors its
# version ranges and is not exercised by CI).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - numpy>=2.0,<2.5
  - scipy>=1.13,<1.18
  - pandas>=2.2,<3.2
  - pyarrow>=16,<27
  - numba>=0.61,<0.69
  - statsmodels>=0.14,<0.16
  - matplotlib-base>=3.9,<3.12
  - pip
  - pip:
      # the humanjoint package of this checkout (the env file sits in workflow/envs/)
      - -e ../..
