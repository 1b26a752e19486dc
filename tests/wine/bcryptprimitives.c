/* Test scaffolding for wine 8, never shipped in an FMU: Rust's standard library on Windows
 * (since Rust 1.78) draws its random seeds from ProcessPrng in bcryptprimitives.dll, which
 * Windows 10 and later have and wine 8 lacks. This DLL, put next to fmu-drive.exe, gives it
 * over BCryptGenRandom (which wine has). tests/fmu_win64.rs builds it with MinGW-w64's gcc. */
#include <windows.h>
#include <bcrypt.h>

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len)
{
    while (len > 0) {
        ULONG n = len > 0x40000000 ? 0x40000000 : (ULONG)len;
        if (BCryptGenRandom(NULL, data, n, BCRYPT_USE_SYSTEM_PREFERRED_RNG) != 0)
            return FALSE;
        data += n;
        len -= n;
    }
    return TRUE;
}
