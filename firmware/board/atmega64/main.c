/* Entry point of the robot images (ATmega64 and the simavr ATmega128 build). */
#include "fw/app.h"
#include "fw/hal.h"

static app_t app;

int main(void)
{
    hal_init();
    app_init(&app);
    for (;;)
        app_poll(&app);
}
