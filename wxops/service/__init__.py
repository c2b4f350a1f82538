"""The nightly go/no-go service: :mod:`~wxops.service.scheduler` schedules and serves
(``serve``), :mod:`~wxops.service.job` runs one job (``run_job``), with its configuration
(:mod:`~wxops.service.config`), file handling (:mod:`~wxops.service.files`), the store's service
tables (:mod:`~wxops.service.store`) and the index page (:mod:`~wxops.service.index`). Import
names from the module that defines them."""
