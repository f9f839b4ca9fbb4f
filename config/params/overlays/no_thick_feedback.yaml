# Twitch study (docs/twitch-study.md): the SRX <-> M.ATP rates no longer see the thick
# filament's tension (they are evaluated at F_thick = 0).
name: no_thick_feedback
description: "SRX rates at F_thick = 0: no thick-filament mechanosensing."
set:
  thick_feedback: false
