# simcov world service
