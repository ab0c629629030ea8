# Builds the C HVAC controller against libd3po.a.
#   make            -> ./hvac_controller (builds libd3po.a in release first)
#   make run MODEL=/tmp/run/model.d3po SERVICE=hvac/pref
# then, from another shell:
#   d3po-train pref set --service hvac/pref 0.6,0.1,0.3,0.6,0.1,0.3,0.6,0.1,0.3
ROOT     ?= ../..
TARGET   ?= $(ROOT)/target/release
CC       ?= cc
CFLAGS   ?= -std=c11 -O2 -Wall -Wextra
# rustc --print native-static-libs for libd3po.a (see include/README.md).
LIBS      = -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc
MODEL    ?= /tmp/run/model.d3po
SERVICE  ?= hvac/pref
STEPS    ?= 600
TICK_MS  ?= 50

hvac_controller: hvac_controller.c libd3po $(ROOT)/include/d3po.h
	$(CC) $(CFLAGS) -I$(ROOT)/include $< $(TARGET)/libd3po.a $(LIBS) -o $@

# Always asks cargo, which rebuilds libd3po.a only if a source changed.
libd3po:
	cd $(ROOT) && cargo build --release -p d3po-ffi

run: hvac_controller
	cd $(ROOT) && cargo build --release --example building_sim
	$(TARGET)/examples/building_sim $(STEPS) $(TICK_MS) ./hvac_controller $(MODEL) $(SERVICE)

clean:
	rm -f hvac_controller

.PHONY: libd3po run clean
