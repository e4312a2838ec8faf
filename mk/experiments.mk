# Experiments as data: the manifest's JSON library, the optional Slurm packages for
# drl-sweep's slurm backend, and the authors' parameter tuning.
#
#   make deps-slurm         slurmctld, slurmd, slurm-client and munge (for tools/slurm-local.sh
#                           and make test-slurm, the slurm backend's tests)
#   make reproduce-tuning   hill-climb each 3-D mountain car scheme from alpha 0.5, lambda 0.8,
#                           epsilon 0.2 and compare with Table 2's parameters (long: not in train)

APT_PKGS += libcjson-dev
SLURM_PKGS := slurmctld slurmd slurm-client munge

.PHONY: deps-slurm reproduce-tuning

#> deps-slurm          Slurm and munge from Debian, for drl-sweep --backend slurm (optional)
# Debian's packages start their system daemons on install unless a policy-rc.d says no; a
# temporary one (exit 101) keeps them stopped: tools/slurm-local.sh starts its own.
deps-slurm: deps-apt
	@sh tools/deps_apt.sh --no-daemons deps-slurm $(SLURM_PKGS)

#> reproduce-tuning    hill-climb each mcar3d scheme from a bad start (long; results/tuning)
reproduce-tuning: build
	DRL_BUILD=$(abspath $(BUILD)) tools/reproduce_tuning.sh $(RESULTS)/tuning
