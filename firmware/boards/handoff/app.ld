/* app.ld: the mps2_an500 application linked at 0x40000, above the hand-off test's first stage
 * (as an OpenCR application sits at 0x08040000 above the ROBOTIS bootloader). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00040000, LENGTH = 768K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}
STACK_SIZE = 8K;
INCLUDE sections.ld
