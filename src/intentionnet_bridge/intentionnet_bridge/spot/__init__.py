"""The real Spot: bosdyn-client session (lease, e-stop, power, velocity) and RealSense cameras."""

from intentionnet_bridge.spot.cameras import CameraError, RealSenseCameras
from intentionnet_bridge.spot.credentials import Credentials, CredentialsError, load_credentials
from intentionnet_bridge.spot.robot import BosdynApi, SpotError, SpotSession

__all__ = ['BosdynApi', 'CameraError', 'Credentials', 'CredentialsError', 'RealSenseCameras', 'SpotError',
           'SpotSession', 'load_credentials']
