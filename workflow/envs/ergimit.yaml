# Conda environment of every rule (used only with --software-deployment-method conda): the pinned
# requirements of environment.txt, and ergimit itself from this checkout (`-e ../..`: pip resolves the
# path from this file's folder, workflow/envs), so that the rules' `python -m ergimit` runs the
# checkout's code.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - pandas==3.1.0
      - pyarrow==26.0.1
      - statsmodels==0.15.0
      - matplotlib==3.11.2
      - numba==0.68.1
      - PyYAML==6.0.3
      - jsonschema==4.26.0
      - pybullet==3.2.7
      - -e ../..
