# Twitch study (docs/twitch-study.md): the RyR values of the cited
# source model of the Rios scheme (Shorten et al. 2007), gamma = 0.2 and
# k-R = 1000 /ms, instead of the paper's Table 1 (0.175, 900 /ms).
name: ryr_shorten2007
description: "RyR gating of the cited source model: gamma = 0.2, k-R = 1000 /ms."
set:
  gamma: 0.2
  kmR: 1000.0
