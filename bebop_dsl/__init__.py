"""bebop: compile robot task descriptions into behavior trees and tune them with BO."""
__version__ = "0.1.0"
