/* QEMU's mps2-an386 (Arm MPS2 with the AN386 FPGA image, Cortex-M4F), as QEMU maps it
   (hw/arm/mps2.c): ZBT SSRAM1, 4 MiB at 0x00000000, holds the vector table and the code
   (QEMU loads the ELF there and starts from the vector table at 0); ZBT SSRAM2&3, 4 MiB at
   0x20000000, is the RAM. A real MCU has flash and a smaller RAM here: see docs/firmware.md. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
