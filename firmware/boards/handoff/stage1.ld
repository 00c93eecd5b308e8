/* stage1.ld: the hand-off test's first stage on mps2: flash 0x0 (256 KiB, below the
 * application at 0x40000), RAM at the top 32 KiB of 256 KiB (the rest is the application's). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20038000, LENGTH = 32K
}
STACK_SIZE = 4K;
INCLUDE sections.ld
