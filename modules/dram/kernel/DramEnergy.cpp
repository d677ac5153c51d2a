// The IDD energy formulas; see DramEnergy.h.
#include "DramEnergy.h"

namespace grug {

namespace {
double ns(uint64_t clocks, const DramConfig& cfg)
{
    return double(clocks) * double(cfg.clockPs()) * 1e-3;
}
} // namespace

double dramActivatePj(const DramPower& p, const DramConfig& cfg)
{
    const double tRas = ns(cfg.tRas, cfg), tRp = ns(cfg.tRp, cfg);
    return p.vdd * (p.idd0 * (tRas + tRp) - (p.idd3n * tRas + p.idd2n * tRp)) * p.devices;
}

double dramReadBurstPj(const DramPower& p, const DramConfig& cfg)
{
    return p.vdd * (p.idd4r - p.idd3n) * ns(cfg.tBurst, cfg) * p.devices;
}

double dramRefreshPj(const DramPower& p, const DramConfig& cfg)
{
    return p.vdd * (p.idd5ab - p.idd3n) * ns(cfg.tRfc, cfg) * p.devices;
}

DramEnergyPj dramEnergy(const DramPower& p, const DramConfig& cfg, const DramActivity& a)
{
    DramEnergyPj e;
    e.activate = double(a.activates) * dramActivatePj(p, cfg);
    e.read = double(a.readBursts) * dramReadBurstPj(p, cfg);
    e.refresh = double(a.refreshes) * dramRefreshPj(p, cfg);
    e.activeStandby = p.vdd * p.idd3n * double(a.activePs) * 1e-3 * p.devices;
    e.prechargedStandby = p.vdd * p.idd2n * double(a.prechargedPs) * 1e-3 * p.devices;
    return e;
}

} // namespace grug
