# Hardware-in-the-loop run of the ball-pushing policies (the paper's real-robot protocol).
#
#   make hil                      the paper's real-robot protocol (7 start poses x 10 trials) for
#                                 the best DRL and CRL policies of the training (drl-eval's
#                                 choice in results/ballpush/eval-*.txt), into results/hil/
#   make hil HIL_DRL=a.qtab HIL_CRL=b.qtab HIL_TRIALS=2 HIL_TRIAL_S=30 HIL_ARGS="--link-mode host"
#
# drl-hil runs drl-field, drl-track, drl-link and the firmware (drl-avrsim with the simavr
# image from `make firmware` when it builds, else drl-robot-emu) as processes over udpm:// in a
# private network namespace (unshare --net: needs root or user namespaces).

APT_PKGS += liblcm-bin iproute2 util-linux libopencv-dev libbox2d-dev

HIL_OUT     ?= $(RESULTS)/hil
HIL_TRIALS  ?= 10
HIL_TRIAL_S ?= 40
HIL_POSES   ?= 0-6
HIL_ARGS    ?=
best_policy = $(shell sed -n 's/.*policy \([^ ]*\.qtab\).*/\1/p' $(RESULTS)/ballpush/eval-$(1).txt 2>/dev/null)
HIL_DRL     ?= $(call best_policy,drl)
HIL_CRL     ?= $(call best_policy,crl)

.PHONY: hil

#> hil                 the paper's 7 x 10 robot protocol in the loop into results/hil [HIL_*=]
hil: deps
	$(MAKE) --no-print-directory build
	@$(MAKE) --no-print-directory firmware || echo "hil: no simavr firmware image; drl-robot-emu stands in for the robot"
	@if [ -z "$(HIL_DRL)$(HIL_CRL)" ]; then \
	    echo "hil: no policies: train first (results/ballpush/eval-*.txt) or give HIL_DRL=... HIL_CRL=..." >&2; exit 2; fi
	DRL_BUILD=$(abspath $(BUILD)) $(BUILD)/bin/drl-hil --out $(HIL_OUT) \
	    $(if $(HIL_DRL),--drl $(HIL_DRL)) $(if $(HIL_CRL),--crl $(HIL_CRL)) \
	    --poses $(HIL_POSES) --trials $(HIL_TRIALS) --trial-s $(HIL_TRIAL_S) $(HIL_ARGS)
