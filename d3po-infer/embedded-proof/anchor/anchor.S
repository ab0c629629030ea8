    .section .rodata.model, "a"
    .balign 16
    .global model
model:
    .incbin "building9d.d3po"
