# Software of every rule (used with `--software-deployment-method conda`; otherwise the active
# Python environment is used). The package itself is found through PYTHONPATH=src (Snakefile).
channels:
  - conda-forge
dependencies:
  - python >=3.11
  - numpy >=1.26
  - scipy >=1.11
  - numba >=0.59
  - xarray >=2024.1
  - netcdf4 >=1.6
  - matplotlib-base >=3.8
  - pyyaml >=6.0
  - jsonschema >=4.0
